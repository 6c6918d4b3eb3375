// End-to-end test of the dashboard: a real `pitwall serve` on loopback with a fresh
// database, lap-time maps written by openapi_synthetic_map into its cache (a real map build takes
// hours; a tiny one is built through the page to watch its job; the shipped maps of the same ids
// are hidden from it), and Debian's Chromium driven headless by playwright-core (no browser
// download). Checks what a strategy engineer would: plan totals on the page equal the API's, a
// validation error sits next to its field, three MPC laps update the plan, the static files'
// headers, and takes a screenshot of every view.
//
//   node tests/dashboard/e2e.mjs --pitwall build/x/cli/pitwall \
//        --synthetic-map build/x/tests/openapi_synthetic_map [--out build/x/dashboard-screenshots] [--keep]
//
// Missing chromium, node_modules or the vendored plotting library FAIL (never skip): run
// scripts/install-dashboard.sh (and apt-get install chromium).
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '..', '..');
const CHROMIUM = process.env.PITWALL_CHROMIUM || '/usr/bin/chromium';

function parseArgs(argv) {
  const a = { keep: false };
  for (let i = 2; i < argv.length; i++) {
    const k = argv[i];
    if (k === '--keep') a.keep = true;
    else if (['--pitwall', '--synthetic-map', '--out'].includes(k)) a[k.slice(2)] = argv[++i];
    else throw new Error(`unknown argument ${k}`);
  }
  return a;
}

const results = [];
let failures = 0;
function check(name, ok, detail = '') {
  results.push({ name, ok });
  if (!ok) failures++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}${detail ? ` — ${detail}` : ''}`);
  return ok;
}
function finish(code) {
  const passed = results.filter((r) => r.ok).length;
  console.log(`dashboard: ${passed} passed, ${results.length - passed} failed`);
  process.exit(code ?? (failures ? 1 : 0));
}
function fatal(msg) {
  check(msg, false);
  finish(1);
}

// ---- Preconditions: fail loudly, never skip.
const args = parseArgs(process.argv);
if (!args.pitwall || !fs.existsSync(args.pitwall)) fatal(`--pitwall BINARY is required and must exist (got ${args.pitwall})`);
if (!args['synthetic-map'] || !fs.existsSync(args['synthetic-map'])) fatal(`--synthetic-map TOOL is required and must exist (got ${args['synthetic-map']})`);
if (!fs.existsSync(CHROMIUM)) fatal(`${CHROMIUM} is missing: apt-get install chromium (scripts/install-deps.sh), then scripts/install-dashboard.sh`);
const require = createRequire(import.meta.url);
let chromium;
try {
  ({ chromium } = require(path.join(here, 'node_modules', 'playwright-core')));
} catch (e) {
  fatal(`tests/dashboard/node_modules/playwright-core is missing: run scripts/install-dashboard.sh (${e.code || e.message})`);
}
if (!fs.existsSync(path.join(repo, 'server', 'dashboard', 'vendor', 'uPlot.esm.js'))) {
  fatal('server/dashboard/vendor/uPlot.esm.js is missing: run scripts/install-dashboard.sh');
}

const outDir = path.resolve(args.out || path.join(process.cwd(), 'dashboard-screenshots'));
fs.mkdirSync(outDir, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'pitwall-dashboard-'));
const cache = path.join(tmp, 'cache');
// The synthetic maps have the inputs, hence the ids, of the maps shipped in data/maps, which the
// server searches first: it gets a data folder of symlinks to data/ but maps/ (removed with tmp;
// rmSync removes the links, not what they point to).
const data = path.join(tmp, 'data');
fs.mkdirSync(data);
for (const name of fs.readdirSync(path.join(repo, 'data'))) {
  if (name !== 'maps') fs.symlinkSync(path.join(repo, 'data', name), path.join(data, name));
}
const env = { ...process.env, PITWALL_CACHE_DIR: cache, PITWALL_DATA_DIR: data, OPENBLAS_NUM_THREADS: '1' };

// ---- Maps: the synthetic Bahrain maps (nominal, in-lap, out-lap) in the server's cache.
const synth = spawnSync(args['synthetic-map'], [path.join(cache, 'maps')], { env, encoding: 'utf8' });
if (synth.status !== 0) fatal(`openapi_synthetic_map failed: ${synth.stderr}`);
const synthLines = synth.stdout.trim().split('\n').map((l) => l.split(' '));
const mapIds = Object.fromEntries(synthLines.map((w) => w.slice(0, 2)));
const mapFiles = Object.fromEntries(synthLines.map((w) => [w[0], w.slice(2).join(' ')]));
if (!mapIds.nominal) fatal(`openapi_synthetic_map printed no nominal map: ${synth.stdout}`);

// ---- The server, on a free loopback port, with one solver worker.
const serverLog = fs.openSync(path.join(tmp, 'server.log'), 'w');
const server = spawn(args.pitwall, ['serve', '--host', '127.0.0.1', '--port', '0', '--db', path.join(tmp, 'service.db'), '--workers', '1'], {
  env, stdio: ['ignore', 'pipe', serverLog],
});
let browser = null;
// Browser first (it writes its profile until it has exited), then the server, then the folder.
async function shutdown() {
  if (browser) await browser.close().catch(() => {});
  browser = null;
  if (server.exitCode === null) {
    const exited = new Promise((resolve) => server.once('exit', resolve));
    server.kill('SIGTERM');
    await Promise.race([exited, new Promise((resolve) => setTimeout(resolve, 15000))]);
  }
}
process.on('exit', () => {
  if (server.exitCode === null) server.kill('SIGKILL');
  if (args.keep) {
    console.log(`kept ${tmp}`);
    return;
  }
  try {
    fs.rmSync(tmp, { recursive: true, force: true, maxRetries: 5 });
  } catch (e) {
    console.log(`could not remove ${tmp}: ${e.code}`);
  }
});
process.on('SIGINT', () => finish(1));

const base = await new Promise((resolve) => {
  let out = '';
  const timer = setTimeout(() => resolve(null), 30000);
  server.stdout.on('data', (d) => {
    out += d;
    const m = out.match(/listening on (http:\/\/127\.0\.0\.1:\d+)/);
    if (m) {
      clearTimeout(timer);
      resolve(m[1]);
    }
  });
  server.on('exit', () => resolve(null));
});
if (!base) fatal(`pitwall serve did not start; log in ${path.join(tmp, 'server.log')}`);

async function apiPost(p, body) {
  const r = await fetch(base + p, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  return { status: r.status, body: await r.json() };
}
// A raw GET (fetch would normalise "..", which is what this must send).
function rawGet(p) {
  const u = new URL(base);
  return new Promise((resolve, reject) => {
    const req = http.request({ host: u.hostname, port: u.port, path: p, method: 'GET' }, (res) => {
      let body = '';
      res.on('data', (d) => (body += d));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body }));
    });
    req.on('error', reject);
    req.end();
  });
}
const num = (text) => Number(String(text).match(/-?\d+(\.\d+)?(e-?\d+)?/)[0]);

// ---- Static files: types, caching, and no way out of the folder.
{
  const index = await rawGet('/');
  check('GET / is the dashboard (text/html; charset=utf-8, no-cache)',
    index.status === 200 && index.headers['content-type'] === 'text/html; charset=utf-8' && index.headers['cache-control'] === 'no-cache' && index.body.includes('id="view-plan"'),
    `${index.status} ${index.headers['content-type']} ${index.headers['cache-control']}`);
  const js = await rawGet('/dashboard/js/main.js');
  check('ES modules are text/javascript', js.status === 200 && js.headers['content-type'].startsWith('text/javascript'), js.headers['content-type']);
  const css = await rawGet('/dashboard/app.css');
  check('CSS is text/css', css.status === 200 && css.headers['content-type'].startsWith('text/css'), css.headers['content-type']);
  const svg = await rawGet('/dashboard/favicon.svg');
  check('SVG is image/svg+xml', svg.status === 200 && svg.headers['content-type'] === 'image/svg+xml', svg.headers['content-type']);
  const lib = await rawGet('/dashboard/vendor/uPlot.esm.js');
  check('the vendored plotting library is served with max-age', lib.status === 200 && /max-age=\d+/.test(lib.headers['cache-control'] || ''), lib.headers['cache-control']);
  const again = await new Promise((resolve) => {
    const u = new URL(base);
    http.get({ host: u.hostname, port: u.port, path: '/dashboard/app.css', headers: { 'If-None-Match': css.headers.etag } }, (res) => {
      res.resume();
      resolve(res.statusCode);
    });
  });
  check('an unchanged file revalidates with 304', again === 304, String(again));
  for (const p of ['/dashboard/../openapi.yaml', '/dashboard/%2e%2e/%2e%2e/etc/passwd', '/dashboard/..%2f..%2fCMakeLists.txt', '/dashboard/.hidden', '/dashboard/static_files.cpp', '/dashboard/vendor/../../server.cpp']) {
    const r = await rawGet(p);
    check(`${p} is refused`, r.status === 404 && !r.body.includes('root:') && !r.body.includes('namespace'), `${r.status}`);
  }
}

// ---- The server serves the test's maps, not the shipped ones of the same ids.
for (const variant of ['nominal', 'in-lap', 'out-lap']) {
  const posted = await apiPost('/v1/maps', { track: 'bahrain', car: 'f1-2021', regulations: 'f1-2014-2021', variant }); // its default grid
  if (posted.status === 202) {
    await fetch(`${base}/v1/jobs/${posted.body.job?.id}/cancel`, { method: 'POST' }); // never leave an hours-long build running
  }
  const got = posted.status === 200 ? await fetch(`${base}/v1/maps/${posted.body.id}/download`) : null;
  const served = got?.ok ? await got.json() : null;
  const own = JSON.parse(fs.readFileSync(mapFiles[variant], 'utf8'));
  check(`the ${variant} map served is the synthetic one, not the shipped data/maps one`,
    posted.body.id === mapIds[variant] && JSON.stringify(served) === JSON.stringify(own),
    `POST ${posted.status} ${posted.body.id}; made by ${served?.provenance?.software} ${served?.provenance?.solver}`);
}

// ---- The browser.
const userData = fs.mkdtempSync(path.join(tmp, 'chromium-'));
try {
  const context = await chromium.launchPersistentContext(userData, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
    viewport: { width: 1280, height: 900 },
    acceptDownloads: true,
  });
  browser = context;
  const page = context.pages()[0] || (await context.newPage());
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => m.type() === 'error' && !/status of 4\d\d/.test(m.text()) && pageErrors.push(m.text()));
  page.setDefaultTimeout(60000);
  const shot = (name) => page.screenshot({ path: path.join(outDir, `${name}.png`), fullPage: true });
  const total = async (view, key) => (await page.locator(`#${view}-totals [data-total="${key}"]`).textContent()).trim();

  await page.goto(base + '/');
  await page.waitForFunction(() => document.documentElement.dataset.ready === 'true' && document.querySelectorAll('#setup-track option').length > 0);
  check('the page loads its modules and the track list from the API', (await page.locator('#setup-track option').count()) >= 1);

  // (1) Maps: the synthetic ones exist (answered at once), a tiny grid is built live.
  for (const variant of ['nominal', 'in-lap', 'out-lap']) {
    await page.selectOption('#map-variant', variant);
    await page.selectOption('#map-grid', '');
    await page.fill('#map-step', '5');
    await page.click('#map-submit');
    await page.waitForFunction(() => ['exists', 'queued', 'running'].includes(document.querySelector('#map-job')?.dataset.state));
    const state = await page.locator('#map-job').getAttribute('data-state');
    if (!check(`the ${variant} map exists for the default inputs`, state === 'exists', `${state}: ${await page.locator('#map-job-status').textContent()}`)) {
      if (!(await page.locator('#map-cancel').isHidden())) await page.click('#map-cancel'); // never leave an hours-long build running
      throw new Error('the synthetic maps are not found by their inputs; openapi_synthetic_map and the server disagree');
    }
  }
  await page.selectOption('#map-variant', 'nominal');
  await page.selectOption('#map-grid', 'custom');
  await page.fill('#map-grid-json', JSON.stringify({
    name: 'tiny', nominal: { fuel_mj: [70, 72, 74, 76, 78, 80], battery_delta_mj: [-1, 0], mass_kg: [760, 800] },
    battery: { fuel_mj: [76], battery_delta_mj: [0], mass_kg: [800], battery_init_mj: [1, 2] },
  }));
  await page.fill('#map-step', '40');
  await page.click('#map-submit');
  const seen = new Set();
  const until = Date.now() + 240000;
  let jobState = '';
  while (Date.now() < until) {
    jobState = (await page.locator('#map-job').getAttribute('data-state')) || '';
    seen.add(`${jobState}:${await page.locator('#map-progress').evaluate((p) => p.value)}`);
    if (['succeeded', 'failed', 'cancelled'].includes(jobState)) break;
    await page.waitForTimeout(250);
  }
  const midway = [...seen].filter((s) => s.startsWith('running:') && Number(s.split(':')[1]) > 0 && Number(s.split(':')[1]) < 100);
  check('a map build shows its progress live and succeeds', jobState === 'succeeded' && midway.length >= 1,
    `${jobState}; ${midway.length} intermediate values; ${await page.locator('#map-job-status').textContent()}`);
  await page.waitForSelector('#maps-table tbody tr:nth-child(4)');
  check('the maps table lists the four maps', (await page.locator('#maps-table tbody tr').count()) === 4);
  // Plans run on the synthetic maps, chosen by id in the menus.
  await page.selectOption('#setup-map-normal', mapIds.nominal);
  await page.selectOption('#setup-map-in_lap', mapIds['in-lap']);
  await page.selectOption('#setup-map-out_lap', mapIds['out-lap']);
  await shot('1-setup-maps');

  // (2) A plan: the page's totals equal the API's for the same request.
  await page.click('#tabs button[data-view="plan"]');
  await page.fill('#plan-laps', '20');
  await page.fill('#plan-fuel', '38');
  await page.fill('#plan-pits', '8');
  await page.click('#plan-submit');
  await page.waitForSelector('#plan-result:not([hidden]) #plan-totals dd');
  const planReq = {
    track: 'bahrain', car: 'f1-2021', regulations: 'f1-2014-2021',
    maps: { normal: mapIds.nominal, in_lap: mapIds['in-lap'], out_lap: mapIds['out-lap'] }, laps: 20, fuel_kg: 38, pit_laps: [8],
  };
  const planApi = await apiPost('/v1/plans', planReq);
  check('the API answers the same plan (stored, 200)', planApi.status === 200, `${planApi.status}`);
  const pr = planApi.body.result;
  for (const [key, want, digits] of [
    ['optimal_race_time_s', pr.optimal.race_time_s, 3], ['heuristic_race_time_s', pr.heuristic.race_time_s, 3], ['gain_s', pr.gain_s, 3],
    ['fuel_load_kg', pr.fuel_load_kg, 2], ['minimum_fuel_load_kg', pr.optimal.minimum_fuel_load_kg, 2],
  ]) {
    const shown = await total('plan', key);
    check(`plan total ${key} on the page equals the API's`, Math.abs(num(shown) - want) <= 0.6 * 10 ** -digits, `page ${shown}, API ${want}`);
  }
  check('the optimal plan is not slower than the heuristic one (eq. 69)', pr.optimal.race_time_s <= pr.heuristic.race_time_s + 1e-6);
  check('the page names the heuristic of the 2014-21 rules', pr.heuristic_rule === 'equal-split' &&
    (await total('plan', 'heuristic_rule')).includes('eq. (69)'), `${pr.heuristic_rule}`);
  check('Fig. 12 has its six panels', (await page.locator('#plan-charts figure.panel').count()) === 6);
  check('the lap table has one row per lap', (await page.locator('#plan-table tbody tr').count()) === 20);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#plan-export-csv')]);
  const csv = fs.readFileSync(await download.path(), 'utf8').trim().split('\n');
  const lap5 = csv[5].split(',');
  check('the CSV export has a header and 20 laps matching the API', csv.length === 21 && csv[0].startsWith('lap,kind,optimal_fuel_mj') &&
    Math.abs(Number(lap5[2]) - pr.optimal.laps[4].fuel_mj) < 1e-9, `${csv.length} lines; ${csv[5]}`);
  const [jdl] = await Promise.all([page.waitForEvent('download'), page.click('#plan-export-json')]);
  const exported = JSON.parse(fs.readFileSync(await jdl.path(), 'utf8'));
  check('the JSON export is the API\'s plan object', exported.id === planApi.body.id && exported.result.optimal.race_time_s === pr.optimal.race_time_s);
  await shot('2-plan');

  // A validation error is shown next to the field it names.
  await page.fill('#plan-laps', '0');
  await page.click('#plan-submit');
  const err = page.locator('.field:has(#plan-laps) .field-error[data-error-for="/laps"]');
  await err.waitFor();
  const errText = await err.textContent();
  check('laps = 0: the API\'s message sits next to the laps field', /laps/i.test(errText) || /range/.test(errText), errText);
  check('the laps field is marked invalid and has the focus', (await page.locator('#plan-laps').getAttribute('aria-invalid')) === 'true' &&
    (await page.evaluate(() => document.activeElement.id)) === 'plan-laps');
  check('no other field shows an error', (await page.locator('#plan-form .field-error').count()) === 1);
  await shot('2b-plan-validation-error');
  await page.fill('#plan-laps', '20');
  check('correcting the field withdraws its message', (await page.locator('#plan-form .field-error').count()) === 0 &&
    (await page.locator('#plan-laps').getAttribute('aria-invalid')) === null);

  // (3) The fuel-load sweep with its optimum.
  await page.click('#tabs button[data-view="sweep"]');
  await page.fill('#sweep-laps', '20');
  await page.fill('#sweep-from', '31');
  await page.fill('#sweep-to', '42');
  await page.fill('#sweep-points', '7');
  await page.click('#sweep-submit');
  await page.waitForSelector('#sweep-result:not([hidden]) #sweep-totals dd');
  const sweepApi = await apiPost('/v1/sweeps', { track: 'bahrain', car: 'f1-2021', regulations: 'f1-2014-2021', maps: planReq.maps, laps: 20, from_kg: 31, to_kg: 42, points: 7, refine: true });
  const shownOpt = await total('sweep', 'optimal_fuel_load_kg');
  check('the sweep\'s optimum on the page equals the API\'s', Math.abs(num(shownOpt) - sweepApi.body.result.optimal_fuel_load_kg) < 0.006, `${shownOpt} vs ${sweepApi.body.result.optimal_fuel_load_kg}`);
  check('Fig. 13 marks the optimum', await page.locator('#chart-sweep-curve').evaluate((f) => f.uplot.data[2].some((v) => v != null)));
  await shot('3-sweep');

  // (4) Live race: three MPC laps, each updating the plan.
  await page.click('#tabs button[data-view="live"]');
  await page.fill('#live-laps', '20');
  await page.fill('#live-fuel', '38');
  await page.fill('#live-pits', '8');
  await page.click('#live-start');
  await page.waitForSelector('#live-result:not([hidden]) [data-total="laps_sent"]');
  const remaining = [await total('live', 'remaining_updated_s')];
  for (let k = 1; k <= 3; k++) {
    check(`lap ${k} is the lap about to start`, (await page.locator('#live-lap').inputValue()) === String(k));
    if (k === 2) {
      // Lap 1 used 2 MJ more fuel and 0.4 MJ more battery than planned.
      const f = Number(await page.locator('#live-fuel-used').inputValue());
      const b = Number(await page.locator('#live-battery').inputValue());
      await page.fill('#live-fuel-used', (f + 2).toFixed(3));
      await page.fill('#live-battery', (b - 0.4).toFixed(3));
    }
    if (k === 3) {
      // An overtake is announced: lap 5 forced to 90 MJ fuel and -1 MJ battery.
      await page.selectOption('#live-event-kind', 'forced');
      await page.fill('#live-event-a', '5');
      await page.fill('#live-event-b', '90');
      await page.fill('#live-event-c', '-1');
      await page.click('#live-event-add');
    }
    await page.click('#live-send');
    await page.waitForFunction((n) => document.querySelector('#live-totals [data-total="laps_sent"]')?.textContent === String(n), k);
    remaining.push(await total('live', 'remaining_updated_s'));
    check(`MPC lap ${k}: the plan now starts at lap ${k}`, (await total('live', 'plan_from_lap')) === String(k));
    const upd = num(await total('live', 'remaining_updated_s'));
    const orig = num(await total('live', 'remaining_original_s'));
    if (k === 1) {
      // Measured exactly as planned: the shrinking-horizon update re-finds the original plan.
      check('MPC lap 1 on plan: the updated plan equals the original', Math.abs(upd - orig) < 0.01, `${upd} vs ${orig}`);
    } else {
      check(`MPC lap ${k} off plan: the updated plan differs from the original`, Math.abs(upd - orig) > 0.01, `${upd} vs ${orig}`);
    }
  }
  check('each MPC lap answered a new plan', new Set(remaining.slice(1)).size === 3, remaining.join(' → '));
  const session = await page.locator('#live-totals [data-total="session"]').textContent();
  const sessions = await (await fetch(`${base}/v1/mpc/sessions/${(await page.locator('#live-session').textContent()).match(/Session ([0-9a-f]+)/)[1]}`)).json();
  check('the API holds the three laps of the session', sessions.laps?.length === 3 && sessions.id.startsWith(session), `${sessions.laps?.length}`);
  const lastPlan = sessions.laps[2].result.plan;
  const remainingApi = lastPlan.laps.reduce((a, l) => a + l.lap_time_s, 0);
  check('the updated plan on the page is the API\'s', Math.abs(num(remaining[3]) - remainingApi) < 0.0015, `${remaining[3]} vs ${remainingApi}`);
  check('the forced allocation is in the updated plan', Math.abs(lastPlan.laps.find((l) => l.lap === 5).fuel_mj - 90) < 1e-6);
  check('Fig. 14 has its five panels', (await page.locator('#live-charts figure.panel').count()) === 5);
  await shot('4-live-race');

  // (5) One lap of the plan (Fig. 5), opened from the plan view.
  await page.click('#tabs button[data-view="plan"]');
  await page.fill('#plan-lap-pick', '3');
  await page.click('#plan-open-lap');
  await page.waitForSelector('#view-lap:not([hidden])');
  check('the lap form is filled from lap 3 of the plan', Math.abs(Number(await page.locator('#lap-fuel').inputValue()) - pr.optimal.laps[2].fuel_mj) < 0.001);
  await page.fill('#lap-step', '20');
  await page.click('#lap-submit');
  await page.waitForSelector('#lap-result:not([hidden]) #lap-totals dd', { timeout: 120000 });
  const lapTime = num(await total('lap', 'lap_time_s'));
  check('the lap solve shows a plausible Bahrain lap time', lapTime > 85 && lapTime < 110, String(lapTime));
  check('Fig. 5 has speed, powers and battery energy', (await page.locator('#lap-charts figure.panel').count()) === 3);
  await shot('5-one-lap');

  // (6) The full race as one NLP (a job): one lap at 20 m against Problem 1 on the synthetic maps.
  await page.click('#tabs button[data-view="direct"]');
  await page.fill('#direct-laps', '1');
  await page.fill('#direct-step', '0.1');
  await page.click('#direct-submit');
  const stepErr = page.locator('.field:has(#direct-step) .field-error[data-error-for="/direct_step_m"]');
  await stepErr.waitFor();
  check('a grid step out of range is named next to its field', /0\.5|range/.test(await stepErr.textContent()), await stepErr.textContent());
  await page.fill('#direct-step', '20');
  await page.click('#direct-submit');
  await page.waitForFunction(() => ['succeeded', 'failed', 'cancelled', 'exists'].includes(document.querySelector('#direct-job')?.dataset.state), null, { timeout: 120000 });
  const directStatus = await page.locator('#direct-job-status').textContent();
  check('the full-race job succeeds and reports its last mass iteration', (await page.locator('#direct-job').getAttribute('data-state')) === 'succeeded' &&
    /mass iteration \d+ done/.test(directStatus), directStatus);
  await page.waitForSelector('#direct-result:not([hidden]) #direct-totals dd');
  const directTime = num(await total('direct', 'direct_race_time_s'));
  const mapTime = num(await total('direct', 'map_race_time_s'));
  check('the full-race optimum is a plausible Bahrain lap', directTime > 85 && directTime < 110, String(directTime));
  check('Problem 1 on the maps is shown beside it', Number.isFinite(mapTime) && mapTime > 0, String(mapTime));
  check('Fig. 11 has fuel, battery and lap-time panels', (await page.locator('#direct-charts figure.panel').count()) === 3);
  await shot('7-full-race');

  // Keyboard: the tab bar works with arrows and Enter; every form control has a label.
  await page.focus('#tabs button[data-view="setup"]');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('Enter');
  check('arrow keys and Enter switch views', await page.locator('#view-plan').isVisible());
  const unlabelled = await page.evaluate(() => [...document.querySelectorAll('input, select, textarea')]
    .filter((el) => el.type !== 'hidden' && !(el.id && document.querySelector(`label[for="${el.id}"]`)) && !el.closest('label') && !el.getAttribute('aria-label'))
    .map((el) => el.id || el.name));
  check('every form control has a label', unlabelled.length === 0, unlabelled.join(', '));

  // Tablet width: no horizontal scrolling, charts follow the width.
  await page.setViewportSize({ width: 820, height: 1180 });
  await page.waitForTimeout(300);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  check('at tablet width (820 px) nothing overflows sideways', overflow <= 1, `${overflow} px`);
  await shot('6-plan-tablet');
  await page.click('#tabs button[data-view="live"]');
  await shot('6b-live-tablet');

  check('no script errors on the page', pageErrors.length === 0, pageErrors.join(' | '));
} catch (e) {
  check(`the browser session ran to its end`, false, e.stack || String(e));
}
console.log(`screenshots in ${outDir}`);
await shutdown();
check('pitwall serve stopped on SIGTERM with exit code 0', server.exitCode === 0, `exit code ${server.exitCode}`);
finish();
