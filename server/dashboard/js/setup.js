// View 1: the race inputs (track, car, regulation set, maps) and map requests, whose build job
// is watched live (server-sent events, or polling as a fallback) and can be cancelled.
import { api, watchJob, ApiError } from './api.js';
import { $, h, clearErrors, showError, fmt } from './dom.js';
import { state, update, carInputs } from './state.js';

const kinds = { normal: 'nominal', in_lap: 'in-lap', out_lap: 'out-lap' };
let maps = [];
let watcher = null;
let currentJob = null;

function fillSelect(select, items, value, labelOf = (x) => x.name || x.id) {
  select.replaceChildren(...items.map((x) => h('option', { value: x.id }, labelOf(x))));
  if (items.some((x) => x.id === value)) select.value = value;
}

function mapLabel(m) {
  if (m.builtin && m.name) return `${m.id.slice(0, 12)} · ${m.name} (built-in)`;
  const r = m.request || {};
  const grid = typeof r.grid === 'object' ? r.grid.name || 'custom' : r.grid || 'default';
  return `${m.id.slice(0, 12)} · ${r.track || 'bahrain'} · ${r.variant || 'nominal'} · ${grid}`;
}

function renderMaps() {
  const body = $('#maps-table tbody');
  body.replaceChildren(
    ...(maps.length
      ? maps.map((m) => {
          const r = m.request || {};
          const grid = typeof r.grid === 'object' ? r.grid.name || 'custom' : r.grid || 'default';
          return h('tr', { 'data-map-id': m.id },
            h('td', { class: 'mono', title: m.id }, m.id.slice(0, 16)),
            h('td', {}, h('span', { class: `badge ${m.status}` }, m.builtin ? 'built-in' : m.status)),
            ...(m.builtin && m.name
              ? [h('td', { colspan: 4 }, m.name)]
              : [h('td', {}, r.track || 'bahrain'), h('td', {}, r.car || 'f1-2021'),
                 h('td', {}, r.variant || 'nominal'), h('td', {}, grid)]),
            h('td', {}, (m.created_at || '').replace('T', ' ').slice(0, 19)));
        })
      : [h('tr', {}, h('td', { colspan: 7, class: 'hint' }, 'No map on this server yet.'))]),
  );
  for (const [key, variant] of Object.entries(kinds)) {
    const sel = $(`#setup-map-${key}`);
    const ready = maps.filter((m) => m.status === 'ready' && (m.request?.variant || 'nominal') === variant);
    sel.replaceChildren(h('option', { value: '' }, 'found by inputs'),
      ...ready.map((m) => h('option', { value: m.id }, mapLabel(m))));
    sel.value = ready.some((m) => m.id === state.maps[key]) ? state.maps[key] : '';
  }
}

export async function loadLists() {
  const form = $('#setup-form');
  clearErrors(form);
  try {
    const [tracks, cars, rules, mapList] = await Promise.all([
      api.get('/v1/tracks'), api.get('/v1/cars'), api.get('/v1/regulations'), api.get('/v1/maps?limit=200'),
    ]);
    fillSelect($('#setup-track'), tracks.items, state.track || 'bahrain',
      (t) => (t.length_m ? `${t.name} (${(t.length_m / 1000).toFixed(3)} km)` : t.name));
    fillSelect($('#setup-car'), cars.items, state.car || 'f1-2021');
    fillSelect($('#setup-regulations'), rules.items, state.regulations || 'f1-2014-2021');
    maps = mapList.items;
    update({ track: $('#setup-track').value, car: $('#setup-car').value, regulations: $('#setup-regulations').value });
    renderMaps();
  } catch (e) {
    showError(form, e);
  }
}

function readSelection() {
  update({
    track: $('#setup-track').value,
    car: $('#setup-car').value,
    regulations: $('#setup-regulations').value,
    maps: { normal: $('#setup-map-normal').value, in_lap: $('#setup-map-in_lap').value, out_lap: $('#setup-map-out_lap').value },
  });
}

function showJob(job) {
  const box = $('#map-job');
  box.hidden = false;
  const pct = Number(job.progress_pct || 0);
  $('#map-progress').value = pct;
  const eta = job.eta_s == null ? '' : `, about ${Math.ceil(job.eta_s)} s left`;
  const counts = job.total ? ` — ${job.done} of ${job.total} points` : '';
  let text = `Map build ${job.state}: ${fmt(pct, 1)} %${counts}${eta}`;
  if (job.state === 'failed' && job.error) text += ` — ${job.error.detail || job.error.title}`;
  $('#map-job-status').textContent = text;
  box.dataset.state = job.state;
  $('#map-cancel').hidden = !['queued', 'running'].includes(job.state);
}

async function requestMap(ev) {
  ev.preventDefault();
  const form = $('#map-form');
  clearErrors(form);
  const body = { ...carInputs(), variant: $('#map-variant').value };
  const grid = $('#map-grid').value;
  if (grid === 'custom') {
    try {
      body.grid = JSON.parse($('#map-grid-json').value);
    } catch (e) {
      showError(form, new ApiError(400, {
        title: 'Not JSON', detail: 'the custom grid is not valid JSON',
        errors: [{ path: '/grid', message: `is not valid JSON (${e.message})` }],
      }));
      return;
    }
  } else if (grid !== '') {
    body.grid = grid;  // empty: the server picks the variant's default grid
  }
  const step = $('#map-step').value.trim();
  if (step !== '') body.step_m = Number.isFinite(Number(step)) ? Number(step) : step;
  $('#map-submit').disabled = true;
  try {
    const r = await api.post('/v1/maps', body);
    if (r.status === 200) {
      $('#map-job').hidden = false;
      $('#map-progress').value = 100;
      $('#map-job-status').textContent = `Map ${r.body.id.slice(0, 16)} exists (${r.body.status}): selected.`;
      $('#map-job').dataset.state = 'exists';
      await refreshMaps(r.body.id, body.variant);
    } else {
      currentJob = r.body.job;
      showJob(currentJob);
      if (watcher) watcher.stop();
      watcher = watchJob(currentJob.id, async (job, err) => {
        if (!job) {
          $('#map-job-status').textContent = `Lost the job's progress: ${err?.message || ''}`;
          return;
        }
        currentJob = job;
        showJob(job);
        if (job.state === 'succeeded') await refreshMaps(r.body.map_id, body.variant);
        else if (['failed', 'cancelled'].includes(job.state)) await refreshMaps();
      });
      await refreshMaps();
    }
  } catch (e) {
    showError(form, e);
  } finally {
    $('#map-submit').disabled = false;
  }
}

async function refreshMaps(select, variant) {
  try {
    maps = (await api.get('/v1/maps?limit=200')).items;
  } catch {
    return;
  }
  if (select) {
    const key = Object.keys(kinds).find((k) => kinds[k] === (variant || 'nominal'));
    update({ maps: { ...state.maps, [key]: select } });
  }
  renderMaps();
}

async function cancelJob() {
  if (!currentJob) return;
  try {
    const r = await api.post(`/v1/jobs/${currentJob.id}/cancel`, {});
    showJob(r.body);
  } catch (e) {
    showError($('#map-form'), e);
  }
}

export function initSetup() {
  for (const id of ['#setup-track', '#setup-car', '#setup-regulations', '#setup-map-normal', '#setup-map-in_lap', '#setup-map-out_lap']) {
    $(id).addEventListener('change', readSelection);
  }
  $('#setup-refresh').addEventListener('click', loadLists);
  $('#map-form').addEventListener('submit', requestMap);
  $('#map-cancel').addEventListener('click', cancelJob);
  $('#map-grid').addEventListener('change', () => {
    const custom = $('#map-grid').value === 'custom';
    $('#map-grid-custom-field').hidden = !custom;
    if (custom && !$('#map-grid-json').value) {
      $('#map-grid-json').value = JSON.stringify({
        name: 'small', nominal: { fuel_mj: [70, 74, 78, 82], battery_delta_mj: [-1, 0], mass_kg: [760, 800] },
        battery: { fuel_mj: [76], battery_delta_mj: [0], mass_kg: [800], battery_init_mj: [1, 2] },
      }, null, 1);
    }
  });
  loadLists();
}
