// Bundles src/viewer.js with three.js into one script (IIFE, minified), for `opspace view`.
// Usage: node build.mjs OUTFILE  (CMake runs it: studies/CMakeLists.txt, target opspace_viewer).
import { build } from 'esbuild';

const outfile = process.argv[2];
if (!outfile) {
  console.error('usage: node build.mjs OUTFILE');
  process.exit(2);
}
await build({
  entryPoints: [new URL('./src/viewer.js', import.meta.url).pathname],
  bundle: true,
  minify: true,
  format: 'iife',
  globalName: 'OpspaceViewer',
  target: 'es2020',
  legalComments: 'eof',
  logLevel: 'warning',
  outfile,
});
