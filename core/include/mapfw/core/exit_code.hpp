#pragma once
// The exit status of every mapfw program, one table (docs/service.md "Exit codes" lists
// them for users): commands throw with one of these, run_cli returns it, the client maps
// gRPC status codes onto it, and the Python module reports it with an RpcError.
namespace mapfw {

enum class ExitCode : int {
  Ok = 0,
  Failed = 1,       // the work failed: a write, a worker that could not start, a refused result
  Usage = 2,        // a bad command line or input file; the message names the option, file or line
  Unreachable = 3,  // the coordinator did not answer (UNAVAILABLE, DEADLINE_EXCEEDED)
  Refused = 4,      // no token, or the token was refused (UNAUTHENTICATED, PERMISSION_DENIED)
  NoSuchJob = 5,    // NOT_FOUND
  InvalidSpec = 6,  // the coordinator refused the job spec, naming the field (INVALID_ARGUMENT)
  JobNotDone = 7,   // a job ended failed or cancelled; what did arrive was printed
};
// A run stopped by a signal exits 128 + the signal, as shells report it (130 for Ctrl-C).
constexpr int kSignalExitBase = 128;

constexpr int exit_status(ExitCode code) { return static_cast<int>(code); }
constexpr ExitCode signal_exit(int signal) { return static_cast<ExitCode>(kSignalExitBase + signal); }

}  // namespace mapfw
