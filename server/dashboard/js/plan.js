// View 2: a race plan (POST /v1/plans), the optimal strategy (Problem 1) against the heuristic
// one (equal shares), lap by lap as in the paper's Fig. 12, with totals and CSV/JSON export.
import { api } from './api.js';
import { $, fmt, fmtTime, renderTotals, numberOf, lapListOf, clearErrors, showError, busy, download, csvOf, table } from './dom.js';
import { linePanel, clearCharts, colors, showSeries } from './charts.js';
import { raceInputs, update, state } from './state.js';

let plan = null; // the stored plan object of the last answer

export function planRequest() {
  const body = { ...raceInputs() };
  const laps = numberOf($('#plan-laps'));
  if (laps !== undefined) body.laps = laps;
  const fuel = numberOf($('#plan-fuel'));
  if (fuel !== undefined) body.fuel_kg = fuel;
  const pits = lapListOf($('#plan-pits'));
  if (pits) body.pit_laps = pits;
  const b0 = numberOf($('#plan-battery'));
  if (b0 !== undefined) body.battery_init_mj = b0;
  return body;
}

// The per-lap series of one strategy.
export function lapSeries(laps) {
  return {
    lap: laps.map((l) => l.lap),
    fuel_mj: laps.map((l) => l.fuel_mj),
    battery_mj: laps.map((l) => l.battery_mj),
    battery_start_mj: laps.map((l) => l.battery_start_mj),
    mass_kg: laps.map((l) => l.mass_kg),
    lap_time_s: laps.map((l) => l.lap_time_s),
  };
}

function pitLines(result) {
  return (result.pit_laps || []).map((p) => p + 0.5);
}

function render() {
  const r = plan.result;
  const o = r.optimal;
  const he = r.heuristic;
  renderTotals($('#plan-totals'), [
    ['optimal_race_time_s', 'Optimal race time', `${fmt(o.race_time_s, 3)} s (${fmtTime(o.race_time_s)})`],
    ['heuristic_race_time_s', 'Heuristic race time', `${fmt(he.race_time_s, 3)} s (${fmtTime(he.race_time_s)})`],
    ['heuristic_rule', 'Heuristic', r.heuristic_rule === 'hold-mid-window' ? 'store held mid-window (2026)' : 'equal split, eq. (69)',
      'the battery rule of the heuristic the plan is compared with'],
    ['gain_s', 'Gain of the optimal plan', `${fmt(r.gain_s, 3)} s`, 'heuristic − optimal race time'],
    ['fuel_load_kg', 'Fuel load', `${fmt(r.fuel_load_kg, 2)} kg (${r.fuel_load_source})`],
    ['minimum_fuel_load_kg', 'Least fuel that finishes', `${fmt(o.minimum_fuel_load_kg, 2)} kg`],
    ['laps', 'Laps', String(r.laps)],
    ['pit_laps', 'Pit stops after laps', (r.pit_laps || []).join(', ') || 'none'],
    ['battery_end_mj', 'Battery at the flag (optimal)', `${fmt(o.battery_end_mj, 3)} MJ`],
    ['status', 'Solver', `${o.status}${o.binding_constraint ? `, binding: ${o.binding_constraint} (lap ${o.binding_lap})` : ''}`],
  ]);
  const os = lapSeries(o.laps);
  const hs = lapSeries(he.laps);
  const diff = r.comparison.laps.map((l) => l.race_time_diff_s);
  const lines = pitLines(r);
  const charts = $('#plan-charts');
  clearCharts(charts);
  const both = (key) => [
    { label: 'Optimal', values: os[key], color: colors.optimal, show: $('#plan-show-optimal').checked },
    { label: 'Heuristic', values: hs[key], color: colors.heuristic, dash: [6, 4], show: $('#plan-show-heuristic').checked },
  ];
  const panels = [
    ['plan-fuel', 'Fuel energy per lap ΔE_f', 'MJ', 'fuel_mj'],
    ['plan-battery', 'Battery energy per lap ΔE_b (+ charges)', 'MJ', 'battery_mj'],
    ['plan-eb', 'Battery energy at the lap start E_b', 'MJ', 'battery_start_mj'],
    ['plan-mass', 'Car mass at the lap start', 'kg', 'mass_kg'],
    ['plan-laptime', 'Lap time', 's', 'lap_time_s'],
  ];
  for (const [id, title, unit, key] of panels) {
    linePanel(charts, { id, title, xLabel: 'lap', yLabel: unit, x: os.lap, series: both(key), lines, sync: 'plan' });
  }
  linePanel(charts, {
    id: 'plan-racediff', title: 'Accumulated race-time difference, heuristic − optimal', xLabel: 'lap', yLabel: 's', x: os.lap,
    series: [{ label: 'Δ race time', values: diff, color: colors.measured }], lines, sync: 'plan',
  });
  const rows = o.laps.map((l, i) => {
    const hl = he.laps[i];
    return [l.lap, l.kind, fmt(l.fuel_mj), fmt(hl.fuel_mj), fmt(l.battery_mj), fmt(hl.battery_mj), fmt(l.battery_start_mj),
      fmt(l.mass_kg, 2), fmt(l.lap_time_s), fmt(hl.lap_time_s), fmt(diff[i])];
  });
  table($('#plan-table'), ['Lap', 'Kind', 'ΔE_f opt (MJ)', 'ΔE_f heur (MJ)', 'ΔE_b opt (MJ)', 'ΔE_b heur (MJ)', 'E_b opt (MJ)', 'Mass opt (kg)', 'Lap opt (s)', 'Lap heur (s)', 'Σ Δt (s)'], rows);
  $('#plan-lap-pick').max = String(o.laps.length);
  $('#plan-result').hidden = false;
}

export function planCsv(p) {
  const r = p.result;
  const header = ['lap', 'kind', 'optimal_fuel_mj', 'optimal_battery_mj', 'optimal_battery_start_mj', 'optimal_mass_kg', 'optimal_lap_time_s',
    'heuristic_fuel_mj', 'heuristic_battery_mj', 'heuristic_battery_start_mj', 'heuristic_mass_kg', 'heuristic_lap_time_s', 'lap_time_diff_s',
    'race_time_diff_s'];
  const rows = r.optimal.laps.map((l, i) => {
    const hl = r.heuristic.laps[i];
    return [l.lap, l.kind, l.fuel_mj, l.battery_mj, l.battery_start_mj, l.mass_kg, l.lap_time_s,
      hl.fuel_mj, hl.battery_mj, hl.battery_start_mj, hl.mass_kg, hl.lap_time_s, r.comparison.laps[i].lap_time_diff_s,
      r.comparison.laps[i].race_time_diff_s];
  });
  return csvOf(header, rows);
}

async function submit(ev) {
  ev.preventDefault();
  const form = $('#plan-form');
  clearErrors(form);
  try {
    const r = await busy(form, $('#plan-busy'), 'Solving the race', () => api.post('/v1/plans', planRequest()));
    plan = r.body;
    update({ lastPlan: plan });
    render();
  } catch (e) {
    showError(form, e);
  }
}

export function initPlan(openLap) {
  $('#plan-form').addEventListener('submit', submit);
  $('#plan-export-csv').addEventListener('click', () => plan && download(`plan-${plan.id.slice(0, 12)}.csv`, 'text/csv', planCsv(plan)));
  $('#plan-export-json').addEventListener('click', () => plan && download(`plan-${plan.id.slice(0, 12)}.json`, 'application/json', JSON.stringify(plan, null, 2)));
  $('#plan-show-optimal').addEventListener('change', (e) => showSeries($('#plan-charts'), 'Optimal', e.target.checked));
  $('#plan-show-heuristic').addEventListener('change', (e) => showSeries($('#plan-charts'), 'Heuristic', e.target.checked));
  $('#plan-open-lap').addEventListener('click', () => {
    if (!state.lastPlan) return;
    const laps = state.lastPlan.result.optimal.laps;
    const n = Math.min(Math.max(1, Number($('#plan-lap-pick').value) || 1), laps.length);
    openLap(laps[n - 1], `lap ${n} of plan ${state.lastPlan.id.slice(0, 12)} (optimal)`);
  });
}
