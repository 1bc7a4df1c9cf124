// SPDX-License-Identifier: Apache-2.0
// The console in a real browser: Debian's chromium, headless, driven over the DevTools
// protocol by puppeteer-core (nothing downloads a browser), against a real daemon fed
// a simulated archive. Every page loads with no console error; the tables show the
// API's numbers and the plots the API's points; acknowledging from the page changes
// the alert in the API. A screenshot of each page goes to OUT_DIR.
//
//   node console_test.cjs STARACC_BINARY OUT_DIR     (NODE_PATH: build/web/node_modules)
// Exit 0 when every check passes; 1 with the failures listed.

'use strict';
const { spawn, execFileSync } = require('node:child_process');
const fs = require('node:fs');
const net = require('node:net');
const os = require('node:os');
const path = require('node:path');
const puppeteer = require('puppeteer-core');

const [binary, outDir] = process.argv.slice(2);
if (!binary || !outDir) {
  console.error('usage: node console_test.cjs STARACC_BINARY OUT_DIR');
  process.exit(2);
}
const browserPath = process.env.CHROMIUM ?? '/usr/bin/chromium';
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function freePort() {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

async function waitFor(what, f, ms = 120000) {
  const until = Date.now() + ms;
  for (;;) {
    try {
      const v = await f();
      if (v) return v;
    } catch { /* not yet */ }
    if (Date.now() > until) throw new Error(`timed out waiting for ${what}`);
    await sleep(250);
  }
}

async function main() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'staracc-console-'));
  fs.mkdirSync(outDir, { recursive: true });
  const token = 'anna-0123456789abcdef';
  fs.writeFileSync(path.join(dir, 'tokens.json'), JSON.stringify({
    tokens: [{ name: 'ops-anna', role: 'operate', token }] }), { mode: 0o600 });
  fs.writeFileSync(path.join(dir, 'c.json'), JSON.stringify({ tokens_file: path.join(dir, 'tokens.json') }));
  // Live orbits (hours back); the CCD's noise doubles from the second orbit on, so alerts
  // open at the third (persistence 2) to acknowledge. The simulator counts its 95-minute
  // orbits from its node epoch, 2026-01-01T00:00:00Z.
  // The pass begins half-way through an orbit about 6 h ago, whatever the time of day:
  // the first orbit is partial but holds half an orbit of samples (a pass that began a
  // minute before an orbit's end would leave too few to judge the healthy unit by).
  const start = 1767225600 + Math.floor((Date.now() / 1000 - 6 * 3600 - 1767225600) / 5700) * 5700 + 2850;
  const second = Math.floor((start - 1767225600) / 5700) + 2;
  execFileSync(binary, ['simulate', '--orbits', '3.2', '--noise', `CCD=2@${second}`, '--start', String(start),
                        '--out', path.join(dir, 'pass.cadu')], { stdio: 'ignore' });
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const log = fs.openSync(path.join(dir, 'serve.log'), 'a');
  const daemon = spawn(binary, ['serve', '--config', path.join(dir, 'c.json'), '--db', path.join(dir, 's.db'),
                                '--listen', `127.0.0.1:${port}`, '--drop-dir', path.join(dir, 'drop'),
                                '--create-dirs', '--drop-settle', '1', '--settle', '0'], { stdio: ['ignore', log, log] });
  let browser;
  try {
    const get = async (p) => (await fetch(base + p)).json();
    await waitFor('the daemon', async () => (await fetch(`${base}/healthz`)).ok, 20000);
    fs.copyFileSync(path.join(dir, 'pass.cadu'), path.join(dir, 'drop', 'pass.cadu'));
    await waitFor('three jobs done', async () => (await get('/api/v1/jobs?state=done')).jobs.length >= 3);
    await waitFor('the alerts', async () => (await get('/api/v1/alerts')).alerts.length > 0);

    browser = await puppeteer.launch({
      executablePath: browserPath, headless: true,
      args: [...(process.getuid?.() === 0 ? ['--no-sandbox'] : []), '--disable-gpu', '--no-first-run'],
    });
    const page = await browser.newPage();
    await page.setViewport({ width: 1400, height: 1000 });
    const errors = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('requestfailed', (r) => errors.push(`${r.url()}: ${r.failure()?.errorText}`));

    // Plots are drawn as they come near the screen; printing draws them all, and so
    // does this, before a full-page screenshot.
    const drawAll = () => page.evaluate(() => new Promise((done) => {
      dispatchEvent(new Event('beforeprint'));
      requestAnimationFrame(() => setTimeout(done));
    }));
    // A plot by its title, scrolled to as a reader would: its x and y data once drawn.
    const plotOf = async (title, within = '') => {
      const sel = `${within} .plot[data-title="${title}"]`;
      const box = await page.$(sel);
      if (!box) return null;
      await box.evaluate((b) => b.scrollIntoView());
      await page.waitForFunction((q) => document.querySelector(q)?.uplot, { timeout: 5000 }, sel);
      return box.evaluate((b) => ({ x: b.uplot.data[0], ys: b.uplot.data.slice(1) }));
    };
    // Opens a console URL; the milliseconds until it was drawn.
    const open = async (url, shot) => {
      errors.length = 0;
      const t0 = Date.now();
      await page.goto(base + url, { waitUntil: 'load' });
      await page.waitForSelector('body[data-ready]', { timeout: 30000 });
      const ms = Date.now() - t0;
      const [ready, drawn] = await page.$eval('body', (b) => [b.dataset.ready, b.dataset.drawnMs]);
      check(ready === 'yes', `${url}: drawn ${drawn} ms after the navigation began (${ms} ms with the test's own waits)`);
      await drawAll();
      await page.screenshot({ path: path.join(outDir, `console-${shot}.png`), fullPage: true });
      check(errors.length === 0, `${url}: no console error${errors.length ? `: ${errors.join(' | ')}` : ''}`);
      return ms;
    };

    // Overview: the latest orbits newest first, their figures as the API has them.
    await open('/', 'overview');
    const latest = (await get('/api/v1/orbits?order=desc&limit=20')).orbits;
    const shown = await page.$$eval('#latest tbody tr[data-orbit].first', (rows) => rows.map((r) => Number(r.dataset.orbit)));
    check(JSON.stringify(shown) === JSON.stringify(latest.map((o) => o.number)), `overview lists orbits ${shown} newest first`);
    const withResult = latest.find((o) => o.headline?.APS);
    const cell = await page.$eval(`#latest tr[data-orbit="${withResult.number}"] td.num`, (td) => td.textContent);
    check(cell === withResult.headline.APS.nea.x.toFixed(2), `overview: orbit ${withResult.number} APS NEA x is ${cell}`);
    // The healthy orbit is within its limits and the noisier ones over them; the alerts
    // open at the third orbit and no earlier.
    // The first orbit's start was not received (the pass began mid-orbit): the table
    // says it is partial, and why, and does not colour its figures as within limits.
    const firstRow = await page.$eval(`#latest tr[data-orbit="${Math.min(...latest.map((o) => o.number))}"]`,
      (tr) => ({ cls: tr.className, tag: !!tr.querySelector('.partial-tag'), why: tr.querySelector('td[title]')?.title ?? '' }));
    check(firstRow.tag && /partial/.test(firstRow.cls) && /start was not received/.test(firstRow.why),
          `overview: the first orbit is marked partial (${firstRow.why.split('\n')[0]})`);
    // The data start 6 h ago, so its orbits carry today's numbers: the first is `o1`.
    const o1 = Math.min(...latest.map((o) => o.number));
    const ccdNea = (o) => page.$eval(`#latest tr[data-orbit="${o}"]:not(.first) td.num`, (td) => td.className);
    check(!/over/.test(await ccdNea(o1)) && /over/.test(await ccdNea(o1 + 1)),
          `overview: CCD NEA x of orbit ${o1} (${await ccdNea(o1)}) within and of orbit ${o1 + 1} (${await ccdNea(o1 + 1)}) over its limit`);
    const opened = (await get('/api/v1/alerts?limit=1000')).alerts;
    check(opened.length > 0 && opened.every((a) => a.first_orbit >= o1 + 2) &&
          opened.some((a) => a.rule === 'nea' && a.subject === 'CCD x' && a.first_orbit === o1 + 2),
          `alerts open from orbit ${o1 + 2} on: ${opened.map((a) => `${a.rule} ${a.subject} at ${a.first_orbit}`).join(', ')}`);
    const firstTrend = await page.$eval('#trends .plot', (p) => p.dataset.title);
    const trendPoints = (await plotOf(firstTrend, '#trends')).x.length;
    check(trendPoints === latest.filter((o) => o.headline && Object.keys(o.headline).length).length,
          `overview: the trend plots ${trendPoints} orbits`);

    const csvHref = await page.$eval('#orbits-csv', (a) => a.getAttribute('href'));
    const csvText = await (await fetch(base + csvHref)).text();
    check(csvText.split('\n').filter((l) => /^\d+,/.test(l)).length === latest.length,
          `overview: the CSV link (${csvHref}) holds a row per orbit`);

    // Orbit: the figures table and the relative residuals are the API's.
    const n = withResult.number;
    await open(`/orbits/@${withResult.id}`, 'orbit');
    const result = (await get(`/api/v1/orbits/${n}`)).result;
    // The pager goes to the orbits before and after in time, by their ids.
    const inTime = [...latest].sort((a, b) => a.start.localeCompare(b.start));
    const at = inTime.findIndex((o) => o.id === withResult.id);
    const pager = await page.$$eval('.pager a', (as) => as.map((a) => [a.rel, a.getAttribute('href')]));
    const want = [at > 0 ? ['prev', `/orbits/@${inTime[at - 1].id}`] : null,
                  at + 1 < inTime.length ? ['next', `/orbits/@${inTime[at + 1].id}`] : null].filter(Boolean);
    check(JSON.stringify(pager) === JSON.stringify(want), `orbit ${n}: the pager links ${JSON.stringify(pager)}`);
    const aps = await page.$$eval('#unit-figures tr[data-unit="APS"] td.num', (tds) => tds.map((t) => t.querySelector('.value').textContent));
    check(aps[0] === result.units.APS.nea.x.toFixed(2) && aps[2] === result.units.APS.nea.z.toFixed(2),
          `orbit ${n}: APS NEA ${aps.slice(0, 3)}`);
    // Under each figure its 95 % interval, the API's.
    const range = await page.$eval('#unit-figures tr[data-unit="APS"] td.num .range', (s) => s.textContent);
    const interval = result.units.APS.nea.interval.x;
    check(range === `${interval.lower.toFixed(2)}–${interval.upper.toFixed(2)}`,
          `orbit ${n}: APS NEA x's interval ${range} (the API ${JSON.stringify(interval)})`);
    // The corrected LSFE: its value where it is shown above 0, else "≤ its upper bound",
    // never green.
    const unitFigures = (await get('/api/v1/figures')).figures.filter((f) => f.list_key && f.scope !== 'pair');
    const k = unitFigures.findIndex((f) => f.name === 'lsfe_corrected');
    const lsfeCells = await page.$$eval('#unit-figures tr[data-unit="CCD"] td.num',
      (tds) => tds.map((t) => ({ text: t.querySelector('.value').textContent, cls: t.className })));
    const corrected = result.units.CCD.lsfe_corrected;
    ['x', 'y', 'z'].forEach((a, i) => {
      const c = lsfeCells[3 * k + i];
      const want = corrected[a] === null ? `≤ ${corrected.interval[a].upper.toFixed(2)}` : corrected[a].toFixed(2);
      check(k >= 0 && c?.text === want && (corrected[a] !== null || /bounded/.test(c.cls)),
            `orbit ${n}: CCD LSFE corrected ${a} shows ${c?.text} (${c?.cls}), the API ${want}`);
    });
    const series = (await get(`/api/v1/orbits/${n}/series?kind=relative&max_points=3000`)).series[0];
    const plotted = await plotOf(`Relative residuals δ x, y in the ${series.frame} frame`);
    check(plotted?.x.length === series.time_unix.length && plotted.ys[0].every((v, i) => v === series.x[i]),
          `orbit ${n}: the relative plot has the API's ${series.returned} points`);
    const nea = (await get(`/api/v1/orbits/${n}/series?kind=nea&unit=APS&max_points=3000`)).series[0];
    const neaPlotted = await plotOf('APS NEA increments x, y');
    check(neaPlotted?.x.length === nea.returned && neaPlotted.ys[1].every((v, i) => v === nea.y[i]),
          `orbit ${n}: Fig. 2's APS NEA increments have the API's ${nea.returned} points`);
    const angle = (await get(`/api/v1/orbits/${n}/series?kind=angle&max_points=3000`)).series[0];
    const anglePlotted = await plotOf('Inter-boresight angle α − nominal, raw and aligned');
    check(anglePlotted?.x.length === angle.returned && angle.returned > 100 &&
          anglePlotted.ys[0].every((v, i) => v === angle.raw[i]) &&
          anglePlotted.ys[1].every((v, i) => v === angle.aligned[i]),
          `orbit ${n}: Fig. 4's angle, raw and aligned, has the API's ${angle.returned} points`);
    // Against the argument of latitude: the same values on the API's u axis.
    await page.select('#against', 'arg_lat');
    const byU = await plotOf('APS NEA increments x, y');
    check(byU?.x.every((v, i) => v === nea.arg_lat_deg[i]) && byU.ys[1].every((v, i) => v === nea.y[i]),
          `orbit ${n}: Fig. 2 against the argument of latitude, ${byU?.x[0]?.toFixed(1)} to ${byU?.x.at(-1)?.toFixed(1)} deg`);
    await drawAll();
    await page.screenshot({ path: path.join(outDir, 'console-orbit-arg-lat.png'), fullPage: true });

    // Alerts: acknowledge the first one from the page; the API has it acknowledged.
    await open('/alerts', 'alerts');
    const first = await page.$eval('#alerts tbody tr', (r) => Number(r.dataset.id));
    await page.type('#token', token);
    await page.$eval('#token', (e) => e.dispatchEvent(new Event('change')));
    await page.type('#comment', 'seen in the browser test');
    await page.click(`#alerts tbody tr[data-id="${first}"] input[type=checkbox]`);
    await page.click('#ack');
    await page.waitForFunction(() => /done|alert/.test(document.getElementById('action-status').textContent) &&
                               !/Working/.test(document.getElementById('action-status').textContent));
    const acked = (await get(`/api/v1/alerts/${first}`)).alert;
    check(acked.ack?.by === 'ops-anna' && acked.ack?.comment === 'seen in the browser test',
          `alert ${first} acknowledged from the page by ${acked.ack?.by}`);
    const alertsHref = await page.$eval('#alerts-csv', (a) => a.getAttribute('href'));
    const alertsCsv = (await (await fetch(base + alertsHref)).text()).trim().split('\n');
    check(alertsCsv[0].startsWith('alert_id,rule,subject') && alertsCsv.some((l) => l.includes(',ack,') && l.includes('ops-anna')),
          `alerts: the CSV link (${alertsHref}) has ${alertsCsv.length - 1} events, the acknowledgement among them`);
    await open(`/alerts/${first}`, 'alert');
    await open('/links', 'links');
    // The rates plotted are the API's: over the intervals they add up to the counters.
    const fed = (await get('/api/v1/links')).links.find((l) => l.counters?.cadus > 0);
    const rates = await get(`/api/v1/links/${encodeURIComponent(fed.name)}/rates`);
    const cadus = rates.cadus_per_s.reduce((sum, r, i) => sum + r * (rates.time_unix[i] - rates.start_unix[i]), 0);
    check(Math.abs(cadus - fed.counters.cadus) < 1e-6 * fed.counters.cadus,
          `links: ${fed.name}'s CADU rates over ${rates.time_unix.length} intervals add up to its ${fed.counters.cadus} CADUs`);
    // Plotted as steps over the intervals, they add up to the same.
    const steps = await plotOf(`${fed.name}: CADUs and samples`, `[data-rates="${fed.name}"]`);
    const plottedCadus = steps ? steps.ys[0].slice(0, -1).reduce((sum, r, i) => sum + r * (steps.x[i + 1] - steps.x[i]), 0) : -1;
    check(Math.abs(plottedCadus - fed.counters.cadus) < 1e-6 * fed.counters.cadus,
          `links: ${fed.name}'s plotted rates (${steps?.x.length - 1} intervals) add up to its CADUs`);

    // A second satellite in the same store, its jobs run by staracc process: the header
    // picks the mission, and every figure and link of the page is that mission's.
    const pj2 = path.join(dir, 'pujiang2.json');
    fs.writeFileSync(pj2, fs.readFileSync(path.join(__dirname, '..', '..', 'schema', 'missions', 'pujiang1.json'), 'utf8')
      .replace('"mission": "PuJiang-1"', '"mission": "PuJiang-2"'));
    execFileSync(binary, ['simulate', '--orbits', '2.2', '--seed', '9', '--start', String(start),
                          '--out', path.join(dir, 'pj2.cadu')], { stdio: 'ignore' });
    // And an earlier pass of it, six orbits before: the orbits between were not received.
    execFileSync(binary, ['simulate', '--orbits', '1.1', '--seed', '8', '--start', String(start - 6 * 5700),
                          '--out', path.join(dir, 'pj2-early.cadu')], { stdio: 'ignore' });
    for (const pass of ['pj2-early.cadu', 'pj2.cadu'])
      execFileSync(binary, ['ingest', '--db', path.join(dir, 's.db'), '--mission', pj2, path.join(dir, pass)], { stdio: 'ignore' });
    execFileSync(binary, ['process', '--db', path.join(dir, 's.db'), '--mission', pj2, '--settle', '0'], { stdio: 'ignore' });
    const missions = await get('/api/v1/missions');
    check(missions.missions.map((m) => m.name).join() === 'PuJiang-1,PuJiang-2' && missions.default === 'PuJiang-1',
          `missions: the store holds ${missions.missions.map((m) => m.name).join(' and ')}, the daemon's own by default`);
    await open('/', 'overview-own-mission');
    const picker = await page.$$eval('#mission-picker option', (o) => o.map((x) => [x.value, x.selected]));
    check(JSON.stringify(picker) === '[["PuJiang-1",true],["PuJiang-2",false]]', `the header picks the mission: ${JSON.stringify(picker)}`);
    await Promise.all([page.waitForNavigation({ waitUntil: 'load' }), page.select('#mission-picker', 'PuJiang-2')]);
    await page.waitForSelector('body[data-ready]', { timeout: 30000 });
    await drawAll();
    await page.screenshot({ path: path.join(outDir, 'console-overview-PuJiang-2.png'), fullPage: true });
    check(new URL(page.url()).searchParams.get('mission') === 'PuJiang-2', `picking PuJiang-2 opens ${page.url()}`);
    const theirs = (await get('/api/v1/orbits?order=desc&limit=20&mission=PuJiang-2')).orbits;
    const listed = await page.$$eval('#latest tbody tr[data-orbit].first', (rows) => rows.map((r) => Number(r.dataset.orbit)));
    const theirOrbits = theirs.filter((o) => !o.gap);
    check(theirOrbits.length >= 2 && JSON.stringify(listed) === JSON.stringify(theirOrbits.map((o) => o.number)),
          `PuJiang-2's overview lists its orbits ${listed.join(', ')} (the API: ${theirOrbits.map((o) => o.number).join(', ')})`);
    // What was not received is a row of the table, as the API lists it (#29).
    const gapRows = await page.$$eval('#latest tbody tr.gap', (rows) => rows.map((r) => r.textContent));
    const apiGap = theirs.find((o) => o.gap)?.gap;
    check(apiGap?.missing_orbits >= 4 && gapRows.length === 1 &&
          gapRows[0].includes(`${apiGap.missing_orbits} orbit(s) missing: nothing received from ${apiGap.from}`),
          `PuJiang-2's overview shows the orbits not received between its passes: "${gapRows[0] ?? ''}"`);
    const hrefs = await page.$$eval('main a[href^="/"]', (as) => as.map((a) => a.getAttribute('href')));
    check(hrefs.length > 0 && hrefs.every((h) => h.includes('mission=PuJiang-2')),
          `every link of PuJiang-2's page keeps the mission (${hrefs.length} links, e.g. ${hrefs[0]})`);
    const noLinks = await page.$eval('#links-summary', (s) => s.textContent).catch(() => '');
    check(noLinks.includes('No link of PuJiang-2 is configured on this daemon'),
          `PuJiang-2's overview says the daemon has no link of it: "${noLinks.trim().slice(0, 80)}"`);
    const done = theirs.find((o) => o.job?.state === 'done');
    const orbitLink = hrefs.find((h) => h.startsWith(`/orbits/@${done?.id}?`));
    check(!!orbitLink, `PuJiang-2's overview links to its orbit ${done?.number}, whose job is done`);
    await open(orbitLink, 'orbit-PuJiang-2');
    const their = await page.$$eval('#unit-figures tr[data-unit="APS"] td.num', (tds) => tds.map((t) => t.querySelector('.value').textContent));
    const theirOrbit = await get(`/api/v1/orbits/@${done.id}?mission=PuJiang-2`);
    check(their.length > 0 && their[0] === theirOrbit.result.units.APS.nea.x.toFixed(2),
          `PuJiang-2's orbit page shows its own APS NEA x (${their[0]}, the API ${theirOrbit.result?.units?.APS?.nea?.x})`);

    // Reads need a token once a reload says so: a new session is asked for one, and
    // with it the page draws.
    fs.writeFileSync(path.join(dir, 'tokens.json'), JSON.stringify({
      tokens: [{ name: 'ops-anna', role: 'operate', token }], tokens_for_reads: true }), { mode: 0o600 });
    daemon.kill('SIGHUP');
    await waitFor('the reload', async () => fs.readFileSync(path.join(dir, 'serve.log'), 'utf8').includes('reload: done'), 10000);
    const fresh = await (await browser.createBrowserContext()).newPage();
    await fresh.goto(`${base}/`, { waitUntil: 'load' });
    await fresh.waitForSelector('body[data-ready]');
    const asked = await fresh.$eval('body', (b) => b.dataset.ready === 'error' && !!document.querySelector('main form input[type=password]'));
    check(asked, 'with tokens_for_reads a session without a token is asked for one');
    await fresh.type('main form input[type=password]', token);
    await fresh.$eval('main form', (f) => f.requestSubmit());
    await fresh.waitForFunction(() => document.body.dataset.ready !== 'error' || !document.querySelector('main form'),
                                { timeout: 15000 });
    await fresh.waitForSelector('body[data-ready="yes"] #latest', { timeout: 15000 });
    const rows = await fresh.$$eval('#latest tbody tr[data-orbit].first', (r) => r.length);
    check(rows === latest.length, `with the token given, the overview draws its ${rows} orbits`);
  } finally {
    if (browser) await browser.close();
    daemon.kill('SIGTERM');
    await new Promise((r) => daemon.once('exit', r));
    if (failures.length) console.log(fs.readFileSync(path.join(dir, 'serve.log'), 'utf8').slice(-4000));
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

main().then(() => {
  if (failures.length) {
    console.error(`${failures.length} check(s) failed:\n  ${failures.join('\n  ')}`);
    process.exit(1);
  }
  console.log('console: every check passed');
}, (e) => {
  console.error(`console test: ${e.stack ?? e}`);
  process.exit(1);
});
