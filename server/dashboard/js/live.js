// View 4: a live race on the shrinking-horizon MPC (POST /v1/mpc/sessions, then one POST
// .../laps per lap with the measured fuel used, battery energy and the events known so far):
// the lap's targets and the updated plan against the original one, as in the paper's Fig. 14.
import { api } from './api.js';
import { $, h, fmt, fmtTime, renderTotals, numberOf, lapListOf, clearErrors, showError, busy, table } from './dom.js';
import { linePanel, clearCharts, colors } from './charts.js';
import { raceInputs } from './state.js';

let session = null; // { id, laps, original: [...laps], battery_init_mj }
let steps = []; // { lap, measured, events, targets, plan: [...laps] }
let events = { pit_stops: [], safety_cars: [], overtakes: [], forced: [] };

const lapFields = ['#live-lap', '#live-fuel-used', '#live-battery', '#live-event-kind', '#live-event-a', '#live-event-b', '#live-event-c', '#live-event-add', '#live-send'];

function definition() {
  const body = { ...raceInputs() };
  const laps = numberOf($('#live-laps'));
  if (laps !== undefined) body.laps = laps;
  const fuel = numberOf($('#live-fuel'));
  if (fuel !== undefined) body.fuel_kg = fuel;
  const pits = lapListOf($('#live-pits'));
  if (pits) body.pit_laps = pits;
  return body;
}

function nextLap() {
  return steps.length ? steps[steps.length - 1].lap + 1 : 1;
}

// The numbers the plan expects at the start of the next lap: what the engineer overwrites
// with the measurement.
function prefill() {
  const k = nextLap();
  $('#live-lap').value = String(k);
  $('#live-lap-label').textContent = String(k);
  const last = steps[steps.length - 1];
  if (last && last.targets) {
    $('#live-fuel-used').value = (last.measured.fuel_used_mj + last.targets.fuel_mj).toFixed(3);
    $('#live-battery').value = (last.measured.battery_mj + last.targets.battery_mj).toFixed(3);
  } else {
    $('#live-fuel-used').value = '0';
    $('#live-battery').value = String(session.battery_init_mj ?? '');
  }
  const done = k > session.laps;
  $('#live-send').disabled = done;
  if (done) $('#live-lap-label').textContent = 'finish';
}

function renderEvents() {
  const items = [
    ...events.pit_stops.map((e, i) => ['pit_stops', i, `Pit stop: in-lap ${e.in_lap}`]),
    ...events.safety_cars.map((e, i) => ['safety_cars', i, `Safety car: laps ${e.first_lap}–${e.last_lap}`]),
    ...events.overtakes.map((e, i) => ['overtakes', i, `Overtake: laps ${e.first_lap}–${e.last_lap}`]),
    ...events.forced.map((e, i) => ['forced', i, `Forced allocation on lap ${e.lap}: ${e.fuel_mj ?? '–'} MJ fuel, ${e.battery_mj ?? '–'} MJ battery`]),
  ];
  $('#live-events').replaceChildren(
    ...(items.length
      ? items.map(([kind, i, text]) => h('li', { 'data-event': kind }, text, ' ',
          h('button', { type: 'button', class: 'small', 'aria-label': `Remove ${text}`, onclick: () => { events[kind].splice(i, 1); renderEvents(); } }, 'Remove')))
      : [h('li', { class: 'hint' }, 'None.')]),
  );
}

function eventKindChanged() {
  const kind = $('#live-event-kind').value;
  const labels = { pit: ['In-lap'], forced: ['Lap', 'Fuel ΔE_f (MJ)', 'Battery ΔE_b (MJ)'], sc: ['First lap', 'Last lap'], ot: ['First lap', 'Last lap'] }[kind];
  ['a', 'b', 'c'].forEach((x, i) => {
    const label = $(`#live-event-${x}-label`);
    const input = $(`#live-event-${x}`);
    label.hidden = input.hidden = i >= labels.length;
    if (i < labels.length) label.textContent = labels[i];
    input.step = kind === 'forced' && i > 0 ? 'any' : '1';
  });
}

function addEvent() {
  const kind = $('#live-event-kind').value;
  const a = numberOf($('#live-event-a'));
  const b = numberOf($('#live-event-b'));
  const c = numberOf($('#live-event-c'));
  if (kind === 'pit') events.pit_stops.push({ in_lap: a });
  else if (kind === 'sc') events.safety_cars.push({ first_lap: a, last_lap: b ?? a });
  else if (kind === 'ot') events.overtakes.push({ first_lap: a, last_lap: b ?? a });
  else {
    const f = { lap: a };
    if (b !== undefined) f.fuel_mj = b;
    if (c !== undefined) f.battery_mj = c;
    events.forced.push(f);
  }
  for (const x of ['a', 'b', 'c']) $(`#live-event-${x}`).value = '';
  renderEvents();
  $('#live-event-a').focus();
}

// Laps 1..N as driven so far (measured energies, the lap times the plans predicted) and as
// planned from the next lap on by the latest update.
function updatedSeries() {
  const n = session.laps;
  const out = { fuel_mj: [], battery_mj: [], battery_start_mj: [], lap_time_s: [] };
  const byLap = new Map(steps.map((s) => [s.lap, s]));
  const last = steps[steps.length - 1];
  for (let k = 1; k <= n; k++) {
    let v = null;
    if (last && k >= last.lap) {
      v = last.plan.find((l) => l.lap === k) || last.plan[k - last.lap];
    } else if (byLap.has(k)) {
      const s = byLap.get(k);
      const nextStep = byLap.get(k + 1);
      const planned = s.plan[0];
      v = {
        fuel_mj: nextStep ? nextStep.measured.fuel_used_mj - s.measured.fuel_used_mj : planned.fuel_mj,
        battery_mj: nextStep ? nextStep.measured.battery_mj - s.measured.battery_mj : planned.battery_mj,
        battery_start_mj: s.measured.battery_mj,
        lap_time_s: planned.lap_time_s,
      };
    } else {
      v = session.original[k - 1];
    }
    for (const key of Object.keys(out)) out[key].push(v ? v[key] : null);
  }
  return out;
}

function render() {
  const last = steps[steps.length - 1];
  const n = session.laps;
  const x = Array.from({ length: n }, (_, i) => i + 1);
  const orig = session.original;
  const upd = updatedSeries();
  const k = last ? last.lap : 1;
  const remainingOrig = orig.filter((l) => l.lap >= k).reduce((a, l) => a + l.lap_time_s, 0);
  const remainingUpd = last ? last.plan.reduce((a, l) => a + l.lap_time_s, 0) : remainingOrig;
  const predicted = upd.lap_time_s.reduce((a, t) => a + (t ?? 0), 0);
  const originalTotal = orig.reduce((a, l) => a + l.lap_time_s, 0);
  renderTotals($('#live-totals'), [
    ['session', 'Session', session.id.slice(0, 12)],
    ['laps_sent', 'Laps sent', String(steps.length)],
    ['plan_from_lap', 'Plan from lap', String(k)],
    ['target_fuel_mj', `Lap ${k} target ΔE_f`, last ? `${fmt(last.targets.fuel_mj)} MJ (${fmt(last.targets.fuel_kg, 3)} kg)` : `${fmt(orig[0].fuel_mj)} MJ`],
    ['target_battery_mj', `Lap ${k} target ΔE_b`, last ? `${fmt(last.targets.battery_mj)} MJ` : `${fmt(orig[0].battery_mj)} MJ`],
    ['remaining_updated_s', `Laps ${k}–${n}, updated plan`, `${fmt(remainingUpd)} s`],
    ['remaining_original_s', `Laps ${k}–${n}, original plan`, `${fmt(remainingOrig)} s`],
    ['predicted_total_s', 'Predicted race time', `${fmt(predicted)} s (${fmtTime(predicted)})`],
    ['original_total_s', 'Original plan race time', `${fmt(originalTotal)} s`],
  ]);
  let acc = 0;
  const diff = x.map((_, i) => {
    if (upd.lap_time_s[i] == null) return null;
    acc += orig[i].lap_time_s - upd.lap_time_s[i];
    return acc;
  });
  const lines = events.pit_stops.map((p) => p.in_lap + 0.5);
  const bands = [
    ...events.safety_cars.map((s) => [s.first_lap - 0.5, s.last_lap + 0.5]),
    ...events.overtakes.map((s) => [s.first_lap - 0.5, s.last_lap + 0.5]),
    ...events.forced.map((f) => [f.lap - 0.5, f.lap + 0.5]),
  ];
  // Where the latest update's plan starts: laps before it were driven.
  const now = { x: k - 0.5, color: 'rgba(214,38,43,0.55)', dash: [] };
  const charts = $('#live-charts');
  clearCharts(charts);
  const pair = (key) => [
    { label: 'Original plan', values: orig.map((l) => l[key]), color: colors.original, dash: [6, 4] },
    { label: 'Driven + updated', values: upd[key], color: colors.updated },
  ];
  for (const [id, title, unit, key] of [
    ['live-fuel', 'Fuel energy per lap ΔE_f', 'MJ', 'fuel_mj'],
    ['live-battery', 'Battery energy per lap ΔE_b (+ charges)', 'MJ', 'battery_mj'],
    ['live-eb', 'Battery energy at the lap start E_b', 'MJ', 'battery_start_mj'],
    ['live-laptime', 'Lap time', 's', 'lap_time_s'],
  ]) {
    linePanel(charts, { id, title, xLabel: 'lap', yLabel: unit, x, series: pair(key), lines: [...lines, now], bands, sync: 'live' });
  }
  linePanel(charts, {
    id: 'live-racediff', title: 'Accumulated race-time difference, original − driven/updated', xLabel: 'lap', yLabel: 's', x,
    series: [{ label: 'Δ race time', values: diff, color: colors.measured }], lines, bands, sync: 'live',
  });
  table($('#live-history'), ['Lap', 'E_f used (MJ)', 'E_b (MJ)', 'Target ΔE_f (MJ)', 'Target ΔE_b (MJ)', 'Remaining time (s)', 'Status'],
    steps.map((s) => [s.lap, fmt(s.measured.fuel_used_mj), fmt(s.measured.battery_mj), fmt(s.targets?.fuel_mj), fmt(s.targets?.battery_mj),
      fmt(s.plan.reduce((a, l) => a + l.lap_time_s, 0)), s.status]));
  $('#live-result').hidden = false;
}

async function start(ev) {
  ev.preventDefault();
  const form = $('#live-start-form');
  clearErrors(form);
  const def = definition();
  try {
    const r = await busy(form, $('#live-start-busy'), 'Planning the race', () => api.post('/v1/mpc/sessions', def));
    const plan = r.body.result.plan;
    session = { id: r.body.id, laps: plan.laps, original: plan.optimal.laps, battery_init_mj: plan.battery_init_mj };
    steps = [];
    events = { pit_stops: (plan.pit_laps || []).map((p) => ({ in_lap: p })), safety_cars: [], overtakes: [], forced: [] };
    $('#live-session').textContent = `Session ${session.id} · ${session.laps} laps · original plan ${fmt(plan.optimal.race_time_s)} s.`;
    lapFields.forEach((id) => ($(id).disabled = false));
    $('#live-lap').readOnly = true;
    renderEvents();
    prefill();
    render();
    $('#live-fuel-used').focus();
  } catch (e) {
    showError(form, e);
  }
}

async function sendLap(ev) {
  ev.preventDefault();
  if (!session) return;
  const form = $('#live-lap-form');
  clearErrors(form);
  const measurement = {
    lap: numberOf($('#live-lap')),
    fuel_mj: numberOf($('#live-fuel-used')),
    battery_mj: numberOf($('#live-battery')),
    events: JSON.parse(JSON.stringify(events)),
  };
  try {
    const r = await busy(form, $('#live-busy'), 'Updating the plan', () => api.post(`/v1/mpc/sessions/${session.id}/laps`, measurement));
    const d = r.body;
    steps.push({ lap: d.lap, measured: d.measured, events: measurement.events, targets: d.targets, plan: d.plan.laps, status: d.status });
    prefill();
    render();
    $('#live-fuel-used').focus();
  } catch (e) {
    showError(form, e);
  }
}

export function initLive() {
  $('#live-start-form').addEventListener('submit', start);
  $('#live-lap-form').addEventListener('submit', sendLap);
  $('#live-event-kind').addEventListener('change', eventKindChanged);
  $('#live-event-add').addEventListener('click', addEvent);
  eventKindChanged();
  renderEvents();
}
