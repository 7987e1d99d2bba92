// Runs a wasm32-wasip1 program under Node's built-in WASI (node:wasi) and exits with its
// exit code: `node --no-warnings wasi-run.mjs PROGRAM.wasm [ARGS...]`.
// The program sees no environment and no preopened directories, only stdio.
import { readFile } from 'node:fs/promises';
import { argv, exit } from 'node:process';
import { WASI } from 'node:wasi';

const [program, ...args] = argv.slice(2);
if (!program) {
  console.error('usage: node --no-warnings wasi-run.mjs PROGRAM.wasm [ARGS...]');
  exit(2);
}
const wasi = new WASI({ version: 'preview1', args: [program, ...args], env: {}, returnOnExit: true });
const module = await WebAssembly.compile(await readFile(program));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
exit(wasi.start(instance) ?? 0);
