// Bundles the pilot page with esbuild: web/src → OUTDIR (index.html, app.js,
// app.css, and their .gz siblings). OUTDIR: `--outdir DIR`, else $AFFORD_WEB_OUT, else ../build/web.
//   node build.mjs [--outdir DIR] [--dev]
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const at = args.indexOf('--outdir');
const outdir = resolve(at >= 0 ? args[at + 1] : process.env.AFFORD_WEB_OUT ?? join(here, '..', 'build', 'web'));
const dev = args.includes('--dev');

mkdirSync(outdir, { recursive: true });
const result = await build({
  entryPoints: [join(here, 'src', 'app.ts')],
  outfile: join(outdir, 'app.js'),
  bundle: true,
  format: 'iife',
  target: 'es2020',
  minify: !dev,
  sourcemap: dev,
  legalComments: 'none',
  metafile: true,
  logLevel: 'warning',
});
for (const f of ['index.html', 'app.css']) copyFileSync(join(here, 'src', f), join(outdir, f));
// Precompressed siblings: the server sends FILE.gz to a browser that accepts
// gzip (a fourth of the bytes over a slow link; PILOT.md "Transport").
for (const f of ['index.html', 'app.css', 'app.js'])
  writeFileSync(join(outdir, `${f}.gz`), gzipSync(readFileSync(join(outdir, f)), { level: 9 }));
const bytes = Object.values(result.metafile.outputs).reduce((s, o) => s + o.bytes, 0);
console.log(`web: ${outdir} (app.js ${(bytes / 1024).toFixed(0)} KiB)`);
