#pragma once
// A job's spec as plain columns (table job_spec_columns, migration 5), so that the results
// database answers SQL by horizon, budget, suite, model or solvers without decoding the protobuf
// blob in jobs.spec; the views jobs_v and episodes_v read them (docs/service.md, "Querying").
#include <cstdint>

#include "mapfw/storage/sqlite.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::storage {

// Writes job `job_id`'s row (inside the caller's transaction).
void insert_job_spec_columns(Database& db, int64_t job_id, const v1::JobSpec& spec);
// Fills the rows of jobs stored before the table existed (or by an older mapfw), once per open.
void backfill_job_spec_columns(Database& db);

}  // namespace mapfw::storage
