// SPDX-License-Identifier: MIT
// The page `qlod view` writes (formats/html_report.h) in headless Debian Chromium, offline: served
// from 127.0.0.1, every other request aborted (harness.mjs). Checks: the viewer starts with no page or
// console error and nothing fetched but the page itself; the table has one row per level (its quads
// reported back); one SVG histogram per level per measure with 18 angle bars and 20 scaled-Jacobian
// bars whose counts sum to the chart's total; moving the level slider (an input event on the range
// control) draws every level, each not blank (pixels differing from the background) and each
// different from the one before; clicking the wireframe box changes the picture. A screenshot per
// level and one without the wireframe go to OUTDIR/view_level<k>.png, view_nowire.png. Last, the same
// page opened from file:// starts its viewer with every level and no error.
// Usage: node tests/clients/view.mjs REPORT.html OUTDIR
// Prints "RESULT {json}"; exit 0 when every check passes, 1 when one fails, 77 when not installed.
import { mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { launch, requireTools, serve } from './harness.mjs';

const [report, outDir] = process.argv.slice(2);
if (!report || !outDir) {
  console.log('usage: node tests/clients/view.mjs REPORT.html OUTDIR');
  process.exit(2);
}
requireTools(['playwright-core']);
mkdirSync(outDir, { recursive: true });
const t0 = performance.now();

const server = await serve({ '/report.html': report });
const browser = await launch(server.origin);
const failures = [];
let result = {};
try {
  await browser.page.goto(`${server.origin}/report.html`);
  await browser.page.waitForFunction(() => window.qlodViewerReady === true, null, { timeout: 30000 }).catch((e) => {
    throw new Error(`viewer did not start: ${e.message}; ${browser.errors.join('; ')}`);
  });
  result = await browser.page.evaluate(() => {
    const rows = [...document.querySelectorAll('table#levels tbody tr')].map((r) => ({
      level: Number(r.dataset.level), quads: Number(r.dataset.quads) }));
    const charts = [...document.querySelectorAll('svg.hist')].map((s) => {
      const counts = [...s.querySelectorAll('rect.bar')].map((b) => Number(b.dataset.count));
      return { measure: s.dataset.measure, level: Number(s.dataset.level), total: Number(s.dataset.total),
               bars: counts.length, sum: counts.reduce((a, b) => a + b, 0) };
    });
    return { rows, charts, viewerLevels: window.qlodViewer.levels };
  });

  // Pixels of the WebGL canvas (preserveDrawingBuffer), compared in the page (only counts come back):
  // lit = pixels off the background colour, diff = pixels that changed since the grab named `against`.
  const grab = (name, against) => browser.page.evaluate(([name, against]) => {
    const c = document.getElementById('view-canvas');
    const o = document.createElement('canvas');
    o.width = c.width;
    o.height = c.height;
    const g = o.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, o.width, o.height).data;
    const far = (a, i, r, gg, b) => Math.abs(a[i] - r) + Math.abs(a[i + 1] - gg) + Math.abs(a[i + 2] - b) > 24;
    let lit = 0, diff = null;
    for (let i = 0; i < d.length; i += 4) if (far(d, i, 0x20, 0x22, 0x2c)) ++lit;
    window.__grabs = window.__grabs || {};
    const p = against ? window.__grabs[against] : null;
    if (p) {
      diff = 0;
      for (let i = 0; i < d.length; i += 4) if (far(d, i, p[i], p[i + 1], p[i + 2])) ++diff;
    }
    window.__grabs[name] = d;
    return { png: c.toDataURL('image/png'), lit, diff, total: o.width * o.height };
  }, [name, against]);
  const save = (name, png) => {
    const file = path.join(outDir, name);
    writeFileSync(file, Buffer.from(png.split(',')[1], 'base64'));
    return file;
  };

  // Every level through the slider, wireframe on (the page's default).
  const levels = [];
  let prev = null;
  for (let k = 0; k < result.viewerLevels; ++k) {
    await browser.page.evaluate((v) => {
      const s = document.getElementById('level');
      s.value = String(v);
      s.dispatchEvent(new Event('input', { bubbles: true }));
    }, k);
    const drawn = await browser.page.evaluate(() => window.qlodViewer.drawn());
    const shot = await grab(`level${k}`, k > 0 ? `level${k - 1}` : null);
    const diffPrev = shot.diff;
    levels.push({ level: k, drawn: drawn.level, triangles: drawn.triangles, edges: drawn.edges, lit: shot.lit,
                  diff_prev: diffPrev, file: save(`view_level${k}.png`, shot.png),
                  quads: result.rows[k] ? result.rows[k].quads : null });
    if (drawn.level !== k) failures.push(`slider at ${k} drew level ${drawn.level}`);
    if (shot.lit < 0.01 * shot.total) failures.push(`level ${k}: blank (${shot.lit} pixels lit)`);
    if (prev && diffPrev < 0.0005 * shot.total) failures.push(`level ${k}: same picture as level ${k - 1} (${diffPrev} pixels differ)`);
    prev = shot;
  }
  // Wireframe off by a click on the box, on the last level drawn.
  await browser.page.click('#wireframe');
  const off = await grab('nowire', `level${result.viewerLevels - 1}`);
  const wireOff = await browser.page.evaluate(() => window.qlodViewer.drawn().wireframe);
  const wireDiff = off.diff ?? 0;
  save('view_nowire.png', off.png);
  if (wireOff !== false) failures.push('clicking the wireframe box did not turn the wireframe off');
  if (wireDiff < 0.001 * off.total) failures.push(`the wireframe toggle changed only ${wireDiff} pixels`);
  result.levels = levels;
  result.wire_diff = wireDiff;

  // The same page from file:// (a fresh tab): it starts and draws, with no error.
  // harness.launch aborts every request off the server; this route (newer routes go first) lets the
  // page's own file through and records anything else the tab asks for.
  const context = browser.page.context();
  const fileUrl = pathToFileURL(path.resolve(report)).href;
  const tabRequests = [];
  await context.route((u) => u.protocol === 'file:', (route) => {
    const u = route.request().url();
    if (u === fileUrl) return route.continue();
    tabRequests.push(u);
    return route.abort();
  });
  const tab = await context.newPage();
  const tabErrors = [];
  tab.on('pageerror', (e) => tabErrors.push(`file:// pageerror: ${e.message}`));
  tab.on('console', (m) => { if (m.type() === 'error') tabErrors.push(`file:// console: ${m.text()}`); });
  await tab.goto(fileUrl);
  const fileOk = await tab.waitForFunction(() => window.qlodViewerReady === true, null, { timeout: 30000 })
    .then(() => true, () => false);
  result.file_url = fileOk ? await tab.evaluate(() => window.qlodViewer.levels) : 0;
  if (!fileOk) failures.push('from file:// the viewer did not start');
  else if (result.file_url !== result.viewerLevels) failures.push(`from file:// the viewer has ${result.file_url} levels`);
  failures.push(...tabErrors.filter((e) => !/favicon/.test(e)));
  if (tabRequests.length) failures.push(`from file:// the page requested ${tabRequests.join(' ')}`);
  await tab.close();
} finally {
  await browser.close();
  await server.close();
}

// The page's structure.
const n = result.viewerLevels ?? 0;
if (!result.rows || result.rows.length !== n) failures.push(`table has ${result.rows?.length} rows, the viewer ${n} levels`);
for (const m of [['angle', 18], ['sj', 20]]) {
  const charts = (result.charts ?? []).filter((c) => c.measure === m[0]);
  if (charts.length !== n) failures.push(`${charts.length} ${m[0]} histograms for ${n} levels`);
  for (const c of charts) {
    if (c.bars !== m[1]) failures.push(`${m[0]} histogram of level ${c.level}: ${c.bars} bars, expected ${m[1]}`);
    if (c.sum !== c.total) failures.push(`${m[0]} histogram of level ${c.level}: bars sum to ${c.sum}, total ${c.total}`);
  }
}
const others = server.log.filter((r) => r.path !== '/report.html' && r.path !== '/favicon.ico');
if (others.length) failures.push(`requests besides the page: ${others.map((r) => r.path).join(' ')}`);
if (browser.blocked.length) failures.push(`requests to other hosts: ${browser.blocked.join(' ')}`);
for (const e of browser.errors) if (!/favicon/.test(e)) failures.push(e);

for (const l of result.levels ?? [])
  console.log(`level ${l.level}: ${l.quads} quads, ${l.triangles} triangles, ${l.edges} edges drawn, ${l.lit} pixels lit, ` +
              `${l.diff_prev ?? '-'} differ from the previous level`);
console.log(`wireframe off: ${result.wire_diff} pixels differ; from file://: ${result.file_url} levels`);
for (const f of failures) console.log(`FAIL: ${f}`);
console.log(`RESULT ${JSON.stringify({ report, levels: (result.levels ?? []).map(({ file, ...rest }) => ({ ...rest, file })),
                                       charts: result.charts, wire_diff: result.wire_diff,
                                       wall_ms: Math.round(performance.now() - t0), failures })}`);
process.exit(failures.length ? 1 : 0);
