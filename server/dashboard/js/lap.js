// View 5: one lap (POST /v1/laps, the minimum-lap-time NLP, Problem 2): speed, power-unit
// powers and battery energy along the lap, as in the paper's Fig. 5. Opened from a plan's lap
// or filled by hand; blank fields take the API's nominal values.
import { api } from './api.js';
import { $, fmt, fmtTime, renderTotals, numberOf, clearErrors, showError, busy } from './dom.js';
import { linePanel, clearCharts, colors } from './charts.js';
import { carInputs } from './state.js';

const kw = (a) => a.map((w) => w / 1000);

function request() {
  const body = { ...carInputs(), samples: 400 };
  for (const [id, key] of [['#lap-fuel', 'fuel_mj'], ['#lap-battery', 'battery_mj'], ['#lap-mass', 'mass_kg'], ['#lap-binit', 'battery_init_mj'],
    ['#lap-step', 'step_m'], ['#lap-time-limit', 'time_limit_s']]) {
    const v = numberOf($(id));
    if (v !== undefined) body[key] = v;
  }
  body.variant = $('#lap-variant').value;
  return body;
}

function render(lap) {
  const r = lap.result;
  const s = r.sensitivities || {};
  renderTotals($('#lap-totals'), [
    ['lap_time_s', 'Lap time', `${fmt(r.lap_time_s, 3)} s (${fmtTime(r.lap_time_s)})`],
    ['status', 'Solver', `${r.status}${r.converged ? '' : ' (not converged)'}`],
    ['top_speed_kph', 'Top speed', `${fmt(r.top_speed_kph, 1)} km/h`],
    ['average_speed_kph', 'Average speed', `${fmt(r.average_speed_kph, 1)} km/h`],
    ['lift_and_coast_m', 'Lift and coast', `${fmt(r.lift_and_coast_m, 0)} m`],
    ['fuel_mj', 'Fuel used', `${fmt(r.energy?.fuel_mj, 3)} MJ`],
    ['battery_delta_mj', 'Battery ΔE_b', `${fmt(r.energy?.battery_delta_mj, 3)} MJ`],
    ['dt_dfuel', '∂T/∂E_f, ∂T/∂E_b, ∂T/∂m', `${fmt(s.dt_dfuel_s_per_mj, 4)} s/MJ, ${fmt(s.dt_dbattery_s_per_mj, 4)} s/MJ, ${fmt(s.dt_dmass_s_per_kg, 4)} s/kg`],
  ]);
  const t = r.trajectory;
  const x = t.s_m;
  const charts = $('#lap-charts');
  clearCharts(charts);
  linePanel(charts, { id: 'lap-speed', title: 'Speed', xLabel: 'distance (m)', yLabel: 'km/h', x, sync: 'lap',
    series: [{ label: 'v', values: t.v_mps.map((v) => v * 3.6), color: colors.optimal, digits: 1 }] });
  linePanel(charts, { id: 'lap-power', title: 'Power-unit powers', xLabel: 'distance (m)', yLabel: 'kW', x, height: 260, sync: 'lap',
    series: [
      { label: 'engine P_e', values: kw(t.p_e_w), color: colors.extra[3], digits: 0 },
      { label: 'MGU-K P_k', values: kw(t.p_k_w), color: colors.extra[1], digits: 0 },
      { label: 'MGU-H P_h', values: kw(t.p_h_w), color: colors.extra[2], digits: 0 },
      { label: 'fuel P_f', values: kw(t.p_f_w), color: colors.extra[4], dash: [4, 3], width: 1, show: false, digits: 0 },
    ] });
  linePanel(charts, { id: 'lap-eb', title: 'Battery energy E_b', xLabel: 'distance (m)', yLabel: 'MJ', x, sync: 'lap',
    series: [{ label: 'E_b', values: t.e_b_j.map((e) => e / 1e6), color: colors.measured }] });
  $('#lap-result').hidden = false;
}

async function submit(ev) {
  ev.preventDefault();
  const form = $('#lap-form');
  clearErrors(form);
  try {
    const r = await busy(form, $('#lap-busy'), 'Solving the lap', () => api.post('/v1/laps', request()));
    render(r.body);
  } catch (e) {
    showError(form, e);
  }
}

// Fills the form from one lap of a plan (its allocation, mass and battery at the start).
export function openLap(planLap, source) {
  $('#lap-fuel').value = planLap.fuel_mj.toFixed(3);
  $('#lap-battery').value = planLap.battery_mj.toFixed(3);
  $('#lap-mass').value = planLap.mass_kg.toFixed(2);
  $('#lap-binit').value = planLap.battery_start_mj.toFixed(3);
  const variant = { normal: 'nominal', in_lap: 'in-lap', out_lap: 'out-lap', 'in-lap': 'in-lap', 'out-lap': 'out-lap' }[planLap.kind];
  if (variant) $('#lap-variant').value = variant;
  $('#lap-source').textContent = `From ${source}.`;
}

export function initLap() {
  $('#lap-form').addEventListener('submit', submit);
}
