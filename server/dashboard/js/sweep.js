// View 3: race time against fuel load (POST /v1/sweeps), the paper's Fig. 13, optimum marked.
import { api } from './api.js';
import { $, fmt, fmtTime, renderTotals, numberOf, lapListOf, clearErrors, showError, busy, download, csvOf } from './dom.js';
import { linePanel, clearCharts, colors } from './charts.js';
import { raceInputs } from './state.js';

let sweep = null;

function request() {
  const body = { ...raceInputs() };
  for (const [id, key] of [['#sweep-laps', 'laps'], ['#sweep-from', 'from_kg'], ['#sweep-to', 'to_kg'], ['#sweep-points', 'points']]) {
    const v = numberOf($(id));
    if (v !== undefined) body[key] = v;
  }
  const pits = lapListOf($('#sweep-pits'));
  if (pits) body.pit_laps = pits;
  body.refine = $('#sweep-refine').checked;
  return body;
}

function allPoints(r) {
  return [...r.points, ...(r.refinement || [])].sort((a, b) => a.fuel_load_kg - b.fuel_load_kg);
}

// "+4.09 s at 38.06 kg", or why there is no number.
function cost(s, kg) {
  if (kg == null) return '–';
  return s == null ? `${fmt(kg, 2)} kg is outside the sweep` : `+${fmt(s, 2)} s at ${fmt(kg, 2)} kg`;
}

function render() {
  const r = sweep.result;
  const infeasible = r.points.filter((p) => p.status === 'infeasible').map((p) => fmt(p.fuel_load_kg, 2));
  const sens = r.sensitivity || {};
  renderTotals($('#sweep-totals'), [
    ['optimal_fuel_load_kg', 'Optimal fuel load', `${fmt(r.optimal_fuel_load_kg, 2)} kg`],
    ['optimal_race_time_s', 'Race time at the optimum', `${fmt(r.optimal_race_time_s, 3)} s (${fmtTime(r.optimal_race_time_s)})`],
    ['minimum_fuel_load_kg', 'Least fuel that finishes', `${fmt(r.minimum_fuel_load_kg, 2)} kg`],
    ['maximum_fuel_load_kg', 'Most fuel allowed', `${fmt(r.maximum_fuel_load_kg, 2)} kg`],
    ['optimum_at_edge', 'Optimum at the range’s edge', r.optimum_at_edge ? `yes — ${r.advice}` : 'no'],
    ['sensitivity', 'Cost of −5 % / +5 % fuel', `${cost(sens.minus_5pct_cost_s, sens.minus_5pct_fuel_kg)}; ${cost(sens.plus_5pct_cost_s, sens.plus_5pct_fuel_kg)}`],
    ['infeasible', 'Cannot finish with', infeasible.length ? `${infeasible.join(', ')} kg` : '–'],
  ]);
  const pts = allPoints(r);
  const x = pts.map((p) => p.fuel_load_kg);
  const t = pts.map((p) => p.race_time_s);
  const best = pts.map((p) => (Math.abs(p.fuel_load_kg - r.optimal_fuel_load_kg) < 1e-9 ? p.race_time_s : null));
  if (!best.some((v) => v != null) && r.optimal_fuel_load_kg != null) {
    // The optimum is not one of the points (refined): add it.
    x.push(r.optimal_fuel_load_kg);
    t.push(null);
    best.push(r.optimal_race_time_s);
    const order = x.map((_, i) => i).sort((a, b) => x[a] - x[b]);
    [x, t, best].forEach((arr) => arr.splice(0, arr.length, ...order.map((i) => arr[i])));
  }
  const charts = $('#sweep-charts');
  clearCharts(charts);
  linePanel(charts, {
    id: 'sweep-curve', title: 'Race time against fuel load (Problem 1 at each load)', xLabel: 'fuel load (kg)', yLabel: 's', x, height: 340,
    series: [
      { label: 'Race time', values: t, color: colors.heuristic },
      { label: 'Optimum', values: best, color: colors.optimal, points: 12, line: false },
    ],
    lines: r.minimum_fuel_load_kg != null ? [r.minimum_fuel_load_kg] : [],
  });
  $('#sweep-result').hidden = false;
}

async function submit(ev) {
  ev.preventDefault();
  const form = $('#sweep-form');
  clearErrors(form);
  try {
    const r = await busy(form, $('#sweep-busy'), 'Sweeping the fuel load', () => api.post('/v1/sweeps', request()));
    sweep = r.body;
    render();
  } catch (e) {
    showError(form, e);
  }
}

export function initSweep() {
  $('#sweep-form').addEventListener('submit', submit);
  $('#sweep-export-json').addEventListener('click', () => sweep && download(`sweep-${sweep.id.slice(0, 12)}.json`, 'application/json', JSON.stringify(sweep, null, 2)));
  $('#sweep-export-csv').addEventListener('click', () => {
    if (!sweep) return;
    const rows = allPoints(sweep.result).map((p) => [p.fuel_load_kg, p.race_time_s, p.status]);
    download(`sweep-${sweep.id.slice(0, 12)}.csv`, 'text/csv', csvOf(['fuel_load_kg', 'race_time_s', 'status'], rows));
  });
}
