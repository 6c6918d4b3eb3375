// View 6: the whole race as one minimum-time problem (POST /v1/races/direct, a job), against
// Problem 1 on the maps and, when asked, the same plan re-solved lap by lap: the paper's
// Fig. 11. The job's progress shows each Ipopt iterate of the solve running (the barrier
// parameter mu falls towards the tolerance as it nears its end) and each mass-profile
// iteration's end; the job can be cancelled.
import { api, watchJob } from './api.js';
import { $, fmt, fmtTime, renderTotals, numberOf, lapListOf, clearErrors, showError, download, csvOf, table } from './dom.js';
import { linePanel, clearCharts, colors } from './charts.js';
import { raceInputs } from './state.js';

let race = null; // the stored object of the last result
let job = null;
let watcher = null;

export function directRequest() {
  const body = { ...raceInputs() };
  const laps = numberOf($('#direct-laps'));
  if (laps !== undefined) body.laps = laps;
  const fuel = numberOf($('#direct-fuel'));
  if (fuel !== undefined) body.fuel_kg = fuel;
  const pits = lapListOf($('#direct-pits'));
  if (pits) body.pit_laps = pits;
  const step = numberOf($('#direct-step'));
  if (step !== undefined) body.direct_step_m = step;
  body.mass_model = $('#direct-mass-model').value;
  if ($('#direct-resolve').checked) body.post_evaluate = true;
  return body;
}

// One line for what the job reports now: the Ipopt iterate, or the end of an outer iteration.
export function progressText(j) {
  const d = j.detail;
  let text = `Full-race solve ${j.state}`;
  if (d && d.iteration_done) {
    text += ` — mass iteration ${d.iteration} done: race ${fmt(d.race_time_s, 3)} s, profile moved ${fmt(d.mass_change_kg, 4)} kg`;
  } else if (d) {
    text += ` — mass iteration ${d.iteration}, Ipopt iteration ${d.nlp_iteration}: objective ${fmt(d.objective_s, 3)} s, ` +
      `μ ${Number(d.mu).toExponential(1)}, inf_pr ${Number(d.inf_pr).toExponential(1)}`;
  }
  if (d) text += `; ${d.nlp_iterations} Ipopt iterations, ${fmt(d.wall_time_s, 1)} s`;
  if (j.state === 'failed' && j.error) text += ` — ${j.error.detail || j.error.title}`;
  return text;
}

function showJob(j) {
  const box = $('#direct-job');
  box.hidden = false;
  box.dataset.state = j.state;
  $('#direct-progress').value = Number(j.progress_pct || 0);
  $('#direct-job-status').textContent = progressText(j);
  if (j.detail && !j.detail.iteration_done) box.dataset.iterates = String(Number(box.dataset.iterates || 0) + 1);
  $('#direct-cancel').hidden = !['queued', 'running'].includes(j.state);
  $('#direct-submit').disabled = ['queued', 'running'].includes(j.state);
}

function render() {
  const d = race.result;
  const c = d.comparison || {};
  const dir = d.direct;
  renderTotals($('#direct-totals'), [
    ['direct_race_time_s', 'Full-race NLP', `${fmt(dir.race_time_s, 3)} s (${fmtTime(dir.race_time_s)})`, 'the whole race as one minimum-time problem'],
    ['map_race_time_s', 'Problem 1 on the maps', `${fmt(c.map_race_time_s, 3)} s`, "the plan's race time read from the lap-time maps"],
    ['resolved_race_time_s', 'Problem 1 re-solved lap by lap', c.resolved_race_time_s == null ? 'not asked' : `${fmt(c.resolved_race_time_s, 3)} s`],
    ['resolved_minus_direct_s', 'What the decomposition costs', c.resolved_minus_direct_s == null ? '–' : `${fmt(c.resolved_minus_direct_s, 3)} s`,
      "Problem 1's plan re-solved lap by lap − the full-race optimum"],
    ['map_minus_direct_s', 'Maps − full race', `${fmt(c.map_minus_direct_s, 3)} s`],
    ['grid', 'Grid', `${fmt(dir.step_m, 1)} m: ${dir.nodes} nodes, ${dir.variables} variables, ${dir.constraints} constraints`],
    ['solver', 'Solver', `${dir.status}: ${dir.mass_iterations} mass iterations (${dir.mass_model}), ${dir.nlp_iterations} Ipopt iterations, ${fmt(dir.wall_time_s, 1)} s`],
  ]);
  const laps = c.laps || [];
  const x = laps.map((l) => l.lap);
  const p1 = d.problem1.laps;
  const lines = (race.request?.pit_laps || []).map((p) => p + 0.5);
  const charts = $('#direct-charts');
  clearCharts(charts);
  const pair = (key) => [
    { label: 'Problem 1 on the maps', values: p1.map((l) => l[key]), color: colors.heuristic },
    { label: 'Full-race NLP', values: dir.laps.map((l) => l[key]), color: colors.optimal, dash: [6, 4] },
  ];
  linePanel(charts, { id: 'direct-fuel', title: 'Fuel energy per lap ΔE_f', xLabel: 'lap', yLabel: 'MJ', x, series: pair('fuel_mj'), lines, sync: 'direct' });
  linePanel(charts, { id: 'direct-battery', title: 'Battery energy per lap ΔE_b (+ charges)', xLabel: 'lap', yLabel: 'MJ', x, series: pair('battery_mj'), lines, sync: 'direct' });
  const times = [
    { label: 'On the maps', values: laps.map((l) => l.map_lap_time_s), color: colors.heuristic },
    { label: 'Full-race NLP', values: laps.map((l) => l.direct_lap_time_s), color: colors.optimal, dash: [6, 4] },
  ];
  if (laps.some((l) => l.resolved_lap_time_s != null)) {
    times.push({ label: 'Re-solved lap by lap', values: laps.map((l) => l.resolved_lap_time_s), color: colors.measured });
  }
  linePanel(charts, { id: 'direct-laptime', title: 'Lap time', xLabel: 'lap', yLabel: 's', x, series: times, lines, sync: 'direct' });
  table($('#direct-table'), ['Lap', 'Kind', 'ΔE_f P1 (MJ)', 'ΔE_f full (MJ)', 'ΔE_b P1 (MJ)', 'ΔE_b full (MJ)', 'Mass full (kg)', 'Lap maps (s)', 'Lap re-solved (s)', 'Lap full (s)'],
    laps.map((l, i) => [l.lap, dir.laps[i].kind, fmt(p1[i].fuel_mj), fmt(dir.laps[i].fuel_mj), fmt(p1[i].battery_mj), fmt(dir.laps[i].battery_mj),
      fmt(dir.laps[i].mass_kg, 2), fmt(l.map_lap_time_s), fmt(l.resolved_lap_time_s), fmt(l.direct_lap_time_s)]));
  $('#direct-result').hidden = false;
}

export function directCsv(o) {
  const d = o.result;
  const header = ['lap', 'kind', 'problem1_fuel_mj', 'direct_fuel_mj', 'problem1_battery_mj', 'direct_battery_mj', 'direct_battery_start_mj',
    'direct_mass_kg', 'map_lap_time_s', 'resolved_lap_time_s', 'direct_lap_time_s'];
  const rows = d.comparison.laps.map((l, i) => {
    const dl = d.direct.laps[i];
    const pl = d.problem1.laps[i];
    return [l.lap, dl.kind, pl.fuel_mj, dl.fuel_mj, pl.battery_mj, dl.battery_mj, dl.battery_start_mj, dl.mass_kg,
      l.map_lap_time_s, l.resolved_lap_time_s, l.direct_lap_time_s];
  });
  return csvOf(header, rows);
}

async function finished(j) {
  if (j.state !== 'succeeded') return;
  race = await api.get(j.result_url);
  render();
}

async function submit(ev) {
  ev.preventDefault();
  const form = $('#direct-form');
  clearErrors(form);
  $('#direct-submit').disabled = true;
  try {
    const r = await api.post('/v1/races/direct', directRequest());
    if (r.status === 200) {
      // Solved before: the stored result, at once.
      race = r.body;
      $('#direct-job').hidden = false;
      $('#direct-job').dataset.state = 'exists';
      $('#direct-job-status').textContent = `Full race ${race.id.slice(0, 16)} was solved before: its stored result.`;
      $('#direct-submit').disabled = false;
      render();
      return;
    }
    job = r.body.job;
    $('#direct-job').dataset.iterates = '0';
    showJob(job);
    if (watcher) watcher.stop();
    watcher = watchJob(job.id, async (j, err) => {
      if (!j) {
        $('#direct-job-status').textContent = `Lost the job's progress: ${err?.message || ''}`;
        return;
      }
      job = j;
      showJob(j);
      try {
        await finished(j);
      } catch (e) {
        showError(form, e);
      }
    });
  } catch (e) {
    $('#direct-submit').disabled = false;
    showError(form, e);
  }
}

async function cancel() {
  if (!job) return;
  try {
    const r = await api.post(`/v1/jobs/${job.id}/cancel`, {});
    showJob(r.body);
  } catch (e) {
    showError($('#direct-form'), e);
  }
}

export function initDirect() {
  $('#direct-form').addEventListener('submit', submit);
  $('#direct-cancel').addEventListener('click', cancel);
  $('#direct-export-csv').addEventListener('click', () => race && download(`race-direct-${race.id.slice(0, 12)}.csv`, 'text/csv', directCsv(race)));
  $('#direct-export-json').addEventListener('click', () => race && download(`race-direct-${race.id.slice(0, 12)}.json`, 'application/json', JSON.stringify(race, null, 2)));
}
