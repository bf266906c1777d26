// Browser benchmark of the dashboard (issue 13): Debian's chromium headless (software WebGL:
// SwiftShader) against the real veritas-server on a loopback port with a fresh data dir.
//   node bench/browser_dashboard.mjs [SERVER_EXE] [--only results|live] [--static-dir DIR] [--compositing gpu|software]
// (--static-dir: the dashboard build to serve, e.g. an older bundle to measure against.
// --compositing: software (the default since 2026-12-18) is what this chromium does by itself on
// a machine without a GPU: the page composited and rastered by the CPU, only WebGL on SwiftShader;
// gpu (the default before) runs all of chromium's drawing through SwiftShader
// (--use-angle=swiftshader: compositing, raster, 2D canvas and WebGL), as the browser test does.)
// 1. The results page of a 100-run study (automotive-push, level 1, 20 repetitions × 5 user
//    models): from navigation start to the five metric charts rendered and their tables in the
//    page (performance.now() in the page), a cold load, then 5 reloads; with and without
//    chart animations. Then, after it, the 3D view's first frame (a finished job's page makes
//    its WebGL view once the results are drawn).
// 2. The live view: frames drawn per second while a level-2 job streams every step
//    (stream.every_n_steps 1; 51 bones and the scene), counted over 5 s by the view itself
//    (canvas data-frames), with the step messages received in the same time.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, '..', 'web-static', 'package.json'));
const { chromium } = require('playwright-core');
const args = process.argv.slice(2);
const onlyAt = args.indexOf('--only');
const only = onlyAt >= 0 ? args.splice(onlyAt, 2)[1] : null;
if (only !== null && !['results', 'live'].includes(only)) throw new Error('--only takes results or live');
const compositingAt = args.indexOf('--compositing');
const compositing = compositingAt >= 0 ? args.splice(compositingAt, 2)[1] : 'software';
if (!['gpu', 'software'].includes(compositing)) throw new Error('--compositing takes gpu or software');
const staticAt = args.indexOf('--static-dir');
const staticDir = staticAt >= 0 ? resolve(args.splice(staticAt, 2)[1]) : null;
const serverExe = resolve(args[0] ?? join(here, '..', 'build', 'bin', 'veritas-server'));
const KEY = 'bench-key-0123456789abc';
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const dataDir = mkdtempSync(join(tmpdir(), 'veritas-bench-'));
const server = spawn(serverExe, ['--listen', '127.0.0.1:0', '--data-dir', dataDir, '--workers', '1', '--api-key', `bench:${KEY}:admin`,
  '--log-format', 'text', '--rate-limit', '1000', ...(staticDir ? ['--static-dir', staticDir] : [])], { stdio: 'ignore' });
let port = 0;
for (let i = 0; i < 200 && !port; i += 1) {
  if (existsSync(join(dataDir, 'port'))) port = Number(readFileSync(join(dataDir, 'port'), 'utf8').trim());
  if (!port) await sleep(50);
}
const base = `http://127.0.0.1:${port}`;
const H = { Authorization: `Bearer ${KEY}`, 'Content-Type': 'application/json' };
const get = async (p) => (await fetch(`${base}/api/v1${p}`, { headers: H })).json();
const post = async (p, b) => (await fetch(`${base}/api/v1${p}`, { method: 'POST', headers: H, body: JSON.stringify(b) })).json();
async function waitJob(id) {
  for (;;) { const j = await get(`/jobs/${id}`); if (['succeeded', 'failed', 'cancelled'].includes(j.status)) return j; await sleep(250); }
}
// CPU seconds of this script's descendant processes (utime + stime, /proc), by kind: chromium's,
// the server's and its simulation workers'.
function cpuS() {
  const procs = [];
  for (const d of readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const stat = readFileSync(`/proc/${d}/stat`, 'utf8');
      const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      const cmd = readFileSync(`/proc/${d}/cmdline`, 'utf8');
      const kind = cmd.includes('veritas-worker') ? 'worker' : cmd.includes('veritas-server') ? 'server' : cmd.includes('chrom') ? 'chromium' : 'other';
      procs.push({ pid: Number(d), ppid: Number(f[1]), cpu: (Number(f[11]) + Number(f[12])) / 100, kind });
    } catch { /* gone meanwhile */ }
  }
  const mine = new Set([process.pid]);
  for (let grew = true; grew;) { grew = false; for (const p of procs) if (!mine.has(p.pid) && mine.has(p.ppid)) { mine.add(p.pid); grew = true; } }
  const sum = { chromium: 0, server: 0, worker: 0 };
  for (const p of procs) if (mine.has(p.pid) && p.kind in sum) sum[p.kind] += p.cpu;
  return sum;
}
const browserCpuS = () => cpuS().chromium;
const loadAverage = () => readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

const browser = await chromium.launch({ executablePath: process.env.VERITAS_CHROMIUM ?? '/usr/bin/chromium', headless: true,
  args: [...(compositing === 'gpu' ? ['--use-angle=swiftshader'] : []), '--enable-unsafe-swiftshader', '--no-sandbox'] });
console.log(`chromium ${browser.version()}, compositing: ${compositing === 'gpu' ? 'SwiftShader (--use-angle=swiftshader)' : 'software, WebGL on SwiftShader'}; load average ${loadAverage()}`);
try {
  // 1. Results of 100 runs.
  if (only !== 'live') {
  const spec = await get('/examples/automotive-push');
  spec.params = { ...spec.params, level: 1, repetitions: 20 };
  const t0 = Date.now();
  const study = await post('/jobs', spec);
  const done = await waitJob(study.id);
  console.log(`study: ${done.progress.runs_total} runs, ${done.status}, simulated in ${((Date.now() - t0) / 1000).toFixed(1)} s (1 worker)`);
  for (const motion of ['reduce', 'no-preference']) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, reducedMotion: motion });
    const page = await context.newPage();
    await page.goto(`${base}/?key=${KEY}#/jobs`);
    await page.waitForSelector('h1');
    const times = [];
    const viewTimes = [];
    for (let i = 0; i < 6; i += 1) {
      await page.goto(`${base}/#/jobs/${study.id}`);
      if (i > 0) await page.reload();
      await page.waitForFunction(() => {
        const cs = [...document.querySelectorAll('figure.metric canvas')];
        // Rendered and, with animations, their last frame drawn (Chart.js renders once per animation frame).
        return cs.length === 5 && cs.every((c) => Number(c.dataset.rendered ?? 0) >= 1) && document.querySelectorAll('table.numbers td').length >= 150;
      }, null, { timeout: 30000, polling: 'raf' });
      const ms = await page.evaluate(() => performance.now());
      times.push(ms);
      await page.waitForFunction(() => Number(document.querySelector('canvas.scene-canvas')?.dataset.frames ?? 0) >= 1, null, { timeout: 30000, polling: 'raf' });
      viewTimes.push(await page.evaluate(() => performance.now()));
      if (i === 5) {
        const marks = await page.evaluate(() => {
          const nav = performance.getEntriesByType('navigation')[0];
          const out = { 'DOMContentLoaded': nav.domContentLoadedEventEnd };
          for (const m of performance.getEntriesByType('mark')) if (m.name.startsWith('veritas:')) out[m.name.slice(8)] = m.startTime;
          return out;
        });
        console.log(`  where the last reload's time went (ms from navigation start): ${Object.entries(marks).map(([k, v]) => `${k} ${v.toFixed(0)}`).join(', ')}, charts drawn ${ms.toFixed(0)}`);
      }
    }
    const [cold, ...warm] = times;
    const warmViews = viewTimes.slice(1);
    console.log(`results page, 100 runs, animations ${motion === 'reduce' ? 'off' : 'on '}: first load ${cold.toFixed(0)} ms, reloads median ${median(warm).toFixed(0)} ms (${warm.map((x) => x.toFixed(0)).join(', ')}); the 3D view's first frame after them: median ${median(warmViews).toFixed(0)} ms (${warmViews.map((x) => x.toFixed(0)).join(', ')}); load average ${loadAverage()}`);
    await context.close();
  }
  }

  // 2. The live view while every step streams.
  if (only !== 'results') {
  const live = await get('/examples/automotive-push');
  live.params = { ...live.params, level: 2, repetitions: 20, stream: { every_n_steps: 1 } };
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  await page.goto(`${base}/?key=${KEY}#/jobs`);
  await page.waitForSelector('h1');
  const job = await post('/jobs', live);
  await page.goto(`${base}/#/jobs/${job.id}`);
  await page.waitForFunction(() => Number(document.querySelector('canvas.scene-canvas')?.dataset.steps ?? 0) > 50, null, { timeout: 60000 });
  const size = await page.evaluate(() => { const c = document.querySelector('canvas.scene-canvas'); return `${c.width}×${c.height}`; });
  const sample = () => page.evaluate(() => { const c = document.querySelector('canvas.scene-canvas'); return { t: performance.now(), frames: Number(c.dataset.frames), steps: Number(c.dataset.steps), received: Number(c.dataset.received) }; });
  const cpuAll0 = cpuS();
  const cpuA = cpuAll0.chromium;
  const a = await sample();
  await sleep(5000);
  const b = await sample();
  const cpuAll1 = cpuS();
  const cpuB = cpuAll1.chromium;
  const s = (b.t - a.t) / 1000;
  const cores = (k) => ((cpuAll1[k] - cpuAll0[k]) / s).toFixed(2);
  const state = await get(`/jobs/${job.id}`);
  console.log(`live view (${size} px, 51 bones, SwiftShader) while the job streams on the same 2 cores: ${((b.frames - a.frames) / s).toFixed(1)} frames/s drawn, ${((b.received - a.received) / s).toFixed(0)} step messages/s received, over ${s.toFixed(1)} s; chromium's CPU ${((1000 * (cpuB - cpuA)) / Math.max(1, b.frames - a.frames)).toFixed(0)} ms per frame drawn; job ${state.status} (${state.progress.runs_done}/${state.progress.runs_total} runs) at the end; cores used: chromium ${cores('chromium')}, server ${cores('server')}, workers ${cores('worker')}; load average ${loadAverage()}`);
  await fetch(`${base}/api/v1/jobs/${job.id}/cancel`, { method: 'POST', headers: H });
  await waitJob(job.id);
  // The view's own cost: a new camera angle every animation frame, nothing simulating.
  const cpuC = browserCpuS();
  const framesC = Number(await page.getAttribute('canvas.scene-canvas', 'data-frames'));
  const r = await page.evaluate(() => new Promise((done) => {
    const btn = document.querySelector('button[data-view="orbit-left"]');
    const c = document.querySelector('canvas.scene-canvas');
    const f0 = Number(c.dataset.frames); const t0 = performance.now();
    const tick = () => { btn.click(); if (performance.now() - t0 < 3000) requestAnimationFrame(tick); else done((Number(c.dataset.frames) - f0) / ((performance.now() - t0) / 1000)); };
    requestAnimationFrame(tick);
  }));
  const cpuD = browserCpuS();
  const framesD = Number(await page.getAttribute('canvas.scene-canvas', 'data-frames'));
  console.log(`live view, the server idle (orbiting every frame): ${r.toFixed(1)} frames/s drawn; chromium's CPU ${((1000 * (cpuD - cpuC)) / Math.max(1, framesD - framesC)).toFixed(0)} ms per frame drawn; load average ${loadAverage()}`);
  await context.close();
  }
} finally {
  await browser.close();
  server.kill('SIGTERM');
  await new Promise((r) => server.once('exit', r));
  rmSync(dataDir, { recursive: true, force: true });
}
