// Runs an exported tristereo ONNX model with ONNX Runtime (onnxruntime-node) on raw float32
// inputs and writes the raw float32 output: the check that another runtime runs our export.
//   node onnx_runtime_run.js MODEL.onnx OUT.bin NAME=FILE.bin:NxCxHxW ...
// Finds onnxruntime-node through NODE_PATH (scripts/setup.sh installs it under
// third_party/onnxruntime-node/node_modules).
'use strict';
const fs = require('fs');
const ort = require('onnxruntime-node');

async function main() {
  const [model, out, ...inputs] = process.argv.slice(2);
  if (!model || !out || inputs.length === 0) {
    throw new Error('usage: node onnx_runtime_run.js MODEL.onnx OUT.bin NAME=FILE.bin:NxCxHxW ...');
  }
  const feeds = {};
  for (const arg of inputs) {
    const m = /^(\w+)=(.+):(\d+(?:x\d+)*)$/.exec(arg);
    if (!m) throw new Error(`bad input '${arg}' (expected NAME=FILE.bin:NxCxHxW)`);
    const dims = m[3].split('x').map(Number);
    const bytes = fs.readFileSync(m[2]);
    const data = new Float32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4);
    if (data.length !== dims.reduce((a, b) => a * b, 1)) {
      throw new Error(`${m[2]}: ${data.length} floats, not ${m[3]}`);
    }
    feeds[m[1]] = new ort.Tensor('float32', Float32Array.from(data), dims);
  }
  const session = await ort.InferenceSession.create(model, {
    intraOpNumThreads: Number(process.env.ORT_THREADS || 2),
  });
  const t0 = process.hrtime.bigint();
  const result = await session.run(feeds);
  const seconds = Number(process.hrtime.bigint() - t0) / 1e9;
  const disparity = result[session.outputNames[0]];
  fs.writeFileSync(out, Buffer.from(disparity.data.buffer));
  console.log(JSON.stringify({output: session.outputNames[0], dims: disparity.dims, seconds}));
}

main().catch((e) => {
  console.error(`onnx_runtime_run: ${e.message}`);
  process.exit(1);
});
