// Writes a MAPF-World-schema Arrow IPC file with the apache-arrow npm package
// (another implementation's writer, as the release's files come from pyarrow's),
// from the rows in EXPECTED (per row: 256 obs bytes, 256 next_obs bytes, 1 action),
// in record batches of BATCH_ROWS rows, so that our reader can be checked on it.
// usage: node write_arrow.cjs NODE_MODULES EXPECTED OUT.arrow BATCH_ROWS
'use strict';
const fs = require('fs');
const path = require('path');
const [modules, expectedPath, outPath, batchRowsText] = process.argv.slice(2);
const arrow = require(path.resolve(modules, 'apache-arrow'));

const expected = fs.readFileSync(expectedPath);
const rows = expected.length / 513;
const batchRows = Number(batchRowsText);
const list = new arrow.FixedSizeList(256, new arrow.Field('item', new arrow.Int8(), true));
const fields = [new arrow.Field('obs', list, true), new arrow.Field('next_obs', list, true),
  new arrow.Field('next_action', new arrow.Int8(), true)];
const schema = new arrow.Schema(fields);
const batches = [];
for (let first = 0; first < rows; first += batchRows) {
  const n = Math.min(batchRows, rows - first);
  const obs = new Int8Array(n * 256), next = new Int8Array(n * 256), act = new Int8Array(n);
  for (let r = 0; r < n; r++) {
    const at = (first + r) * 513;
    for (let k = 0; k < 256; k++) {
      obs[r * 256 + k] = expected[at + k];
      next[r * 256 + k] = expected[at + 256 + k];
    }
    act[r] = expected[at + 512];
  }
  const listData = (values) => arrow.makeData({ type: list, length: n, nullCount: 0,
    child: arrow.makeData({ type: new arrow.Int8(), length: n * 256, nullCount: 0, data: values }) });
  const data = arrow.makeData({ type: new arrow.Struct(fields), length: n, nullCount: 0,
    children: [listData(obs), listData(next), arrow.makeData({ type: new arrow.Int8(), length: n, nullCount: 0, data: act })] });
  batches.push(new arrow.RecordBatch(schema, data));
}
fs.writeFileSync(outPath, arrow.tableToIPC(new arrow.Table(batches), 'file'));
console.log(JSON.stringify({ rows, batches: batches.length }));
