// ONNX Runtime peer of gapf-bench-detect --peer ort: times the forward pass of the same ONNX file on
// the same input tensor, with the same thread count, so that OpenCV DNN's figure has a reference.
// Benchmark only: gapf never depends on ONNX Runtime.
//
//   node ort-peer.mjs --model M.onnx --input blob.f32 --shape 1,3,640,640 --threads T [--ort-dir DIR]
//
// onnxruntime-node is looked up from --ort-dir, then $GAPF_ORT_DIR, then this script's folder
// (install: `npm install --ignore-scripts --no-save onnxruntime-node` in tools/bench-detect, which is
// gitignored; the package ships its own libonnxruntime, its install script only fetches GPU extras).
// Protocol: one JSON line {"ready": true, ...} (or {"ready": false, "error": ...} and exit 3), then
// for each stdin line "run K" K timed session.run calls, answered by {"ms": [...]}; "quit" ends.
import { createRequire } from 'node:module';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import readline from 'node:readline';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];

function say(obj) { process.stdout.write(JSON.stringify(obj) + '\n'); }

const here = path.dirname(fileURLToPath(import.meta.url));
const dirs = [args['ort-dir'], process.env.GAPF_ORT_DIR, here].filter(Boolean);
let ort = null;
let ortVersion = '';
const tried = [];
for (const d of dirs) {
  try {
    const req = createRequire(path.join(path.resolve(d), 'noop.js'));
    ort = req('onnxruntime-node');
    try { ortVersion = req('onnxruntime-node/package.json').version; } catch (e) { ortVersion = '?'; }
    break;
  } catch (e) {
    tried.push(d);
  }
}
if (!ort) {
  say({ ready: false, error: 'onnxruntime-node not found under ' + tried.join(', ') +
        ' (npm install --ignore-scripts --no-save onnxruntime-node in one of them)' });
  process.exit(3);
}

try {
  const threads = Number(args.threads || 1);
  const shape = args.shape.split(',').map(Number);
  const buf = readFileSync(args.input);
  const data = new Float32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4);
  if (data.length !== shape.reduce((a, b) => a * b, 1)) throw new Error('input size does not match --shape');
  const session = await ort.InferenceSession.create(args.model, {
    intraOpNumThreads: threads,
    interOpNumThreads: 1,
    executionMode: 'sequential',
    graphOptimizationLevel: 'all',
  });
  const feeds = { [session.inputNames[0]]: new ort.Tensor('float32', data, shape) };
  say({ ready: true, version: ortVersion,
        threads, inputs: session.inputNames, outputs: session.outputNames });
  const rl = readline.createInterface({ input: process.stdin });
  for await (const line of rl) {
    const [cmd, n] = line.trim().split(/\s+/);
    if (cmd === 'quit') break;
    if (cmd !== 'run') { say({ error: 'unknown command ' + cmd }); continue; }
    const ms = [];
    for (let i = 0; i < Number(n); ++i) {
      const t0 = process.hrtime.bigint();
      await session.run(feeds);
      ms.push(Number(process.hrtime.bigint() - t0) / 1e6);
    }
    say({ ms });
  }
  process.exit(0);
} catch (e) {
  say({ ready: false, error: String(e && e.message ? e.message : e) });
  process.exit(3);
}
