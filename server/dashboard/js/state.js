// What the views share: the race inputs chosen in Setup (track, car, rules, maps) and the
// last plan (for "open lap in One lap"). Views read raceInputs() when they build a request.
const listeners = new Set();

export const state = {
  track: '',
  car: '',
  regulations: '',
  maps: { normal: '', in_lap: '', out_lap: '' }, // '' = found by inputs
  lastPlan: null,
};

export function onChange(fn) {
  listeners.add(fn);
}

export function update(patch) {
  Object.assign(state, patch);
  for (const fn of listeners) fn(state);
}

// The request members every race request shares; blanks are left to the API's defaults.
export function raceInputs() {
  const out = {};
  if (state.track) out.track = state.track;
  if (state.car) out.car = state.car;
  if (state.regulations) out.regulations = state.regulations;
  const maps = Object.fromEntries(Object.entries(state.maps).filter(([, v]) => v));
  if (Object.keys(maps).length) out.maps = maps;
  return out;
}

// The members a lap or map request takes (no maps).
export function carInputs() {
  const out = {};
  if (state.track) out.track = state.track;
  if (state.car) out.car = state.car;
  if (state.regulations) out.regulations = state.regulations;
  return out;
}
