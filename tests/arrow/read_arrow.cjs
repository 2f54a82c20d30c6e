// Reads an exported Arrow dataset with the apache-arrow npm package (a real
// Arrow implementation, not ours) and compares every value with the rows the
// test wrote to EXPECTED (per row: 256 obs bytes, [256 next_obs bytes,] 1 action).
// usage: node read_arrow.cjs NODE_MODULES DATASET_DIR EXPECTED mapf-world|mapf-gpt
// Prints one JSON object: files, per-file reader facts, schema, rows, mismatches.
'use strict';
const fs = require('fs');
const path = require('path');
const [modules, dir, expectedPath, schema] = process.argv.slice(2);
const arrow = require(path.resolve(modules, 'apache-arrow'));

const world = schema === 'mapf-world';
const rowBytes = world ? 513 : 257;
const expected = fs.readFileSync(expectedPath);
const files = fs.readdirSync(dir).filter((f) => f.endsWith('.arrow')).sort();
const out = { files, file_format: [], batches: [], schema: null, rows: 0, mismatches: 0, first_mismatch: null };
let row = 0;
const mismatch = (what) => {
  out.mismatches += 1;
  if (!out.first_mismatch) out.first_mismatch = `row ${row}: ${what}`;
};
const sameBytes = (vector, at, what) => {
  const values = vector ? vector.toArray() : null;  // an Int8Array
  if (!values || values.length !== 256) return mismatch(`${what}: ${values ? values.length : 'no'} values`);
  for (let k = 0; k < 256; k++) if (values[k] !== expected[at + k]) return mismatch(`${what}[${k}] = ${values[k]}`);
};
for (const f of files) {
  const bytes = fs.readFileSync(path.join(dir, f));
  const reader = arrow.RecordBatchReader.from(bytes);
  reader.open();
  out.file_format.push(reader.isFile());  // the IPC *file* format (footer), not a stream
  const table = new arrow.Table(reader.readAll());
  out.batches.push(table.batches.length);
  const fields = table.schema.fields.map((x) => ({
    name: x.name, type: String(x.type), typeId: x.type.typeId, nullable: x.nullable,
    listSize: x.type.listSize, child: x.type.children ? String(x.type.children[0].type) : null,
    childName: x.type.children ? x.type.children[0].name : null,
  }));
  if (out.schema === null) out.schema = fields;
  else if (JSON.stringify(out.schema) !== JSON.stringify(fields)) mismatch(`${f}: another schema`);
  const obs = table.getChild(world ? 'obs' : 'input_tensors');
  const next = world ? table.getChild('next_obs') : null;
  const act = table.getChild(world ? 'next_action' : 'gt_actions');
  for (let i = 0; i < table.numRows; i++, row++) {
    const at = row * rowBytes;
    if (at + rowBytes > expected.length) { mismatch('more rows than expected'); break; }
    sameBytes(obs.get(i), at, 'obs');
    if (world) sameBytes(next.get(i), at + 256, 'next_obs');
    if (act.get(i) !== expected[at + rowBytes - 1]) mismatch(`action ${act.get(i)}`);
  }
  out.rows += table.numRows;
}
if (out.rows * rowBytes !== expected.length) mismatch(`read ${out.rows} rows, expected ${expected.length / rowBytes}`);
console.log(JSON.stringify(out));
