// Small DOM helpers shared by the views: element creation, number formatting, busy states and
// the problem+json display next to the field each error names.
import { ApiError } from './api.js';

export const $ = (sel, root = document) => root.querySelector(sel);
export const $$ = (sel, root = document) => [...root.querySelectorAll(sel)];

export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') el.className = v;
    else if (k === 'text') el.textContent = v;
    else if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
    else el.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

export function fmt(v, digits = 3) {
  if (v === null || v === undefined || Number.isNaN(v)) return '–';
  if (typeof v !== 'number') return String(v);
  return v.toFixed(digits);
}

// "1:32.345" for lap and race times.
export function fmtTime(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return '–';
  const m = Math.floor(s / 60);
  const r = s - 60 * m;
  return m > 0 ? `${m}:${r.toFixed(3).padStart(6, '0')}` : `${r.toFixed(3)} s`;
}

// A definition list of totals; each <dd> carries data-total=<key> (the tests read them).
export function renderTotals(dl, rows) {
  // <div> groups keep each term with its value in the grid (allowed inside <dl>).
  dl.replaceChildren(
    ...rows.map(([key, label, value, title]) =>
      h('div', {}, h('dt', { title }, label), h('dd', { 'data-total': key }, value))),
  );
}

// Optional numeric input: undefined when blank (the API's default applies); NaN stays NaN so the
// server names the field (the dashboard never second-guesses the API's validation).
export function numberOf(input) {
  const t = input.value.trim();
  if (t === '') return undefined;
  const v = Number(t);
  return Number.isFinite(v) ? v : t;
}

// "10, 35" -> [10, 35]; anything that is not a whole number is sent as is for the API to name.
export function lapListOf(input) {
  const t = input.value.trim();
  if (!t) return undefined;
  return t.split(/[\s,;]+/).filter(Boolean).map((x) => (/^\d+$/.test(x) ? Number(x) : x));
}

export function clearErrors(form) {
  for (const el of $$('.field-error', form)) el.remove();
  for (const el of $$('[aria-invalid="true"]', form)) {
    el.removeAttribute('aria-invalid');
    const ids = (el.getAttribute('aria-describedby') || '').split(' ').filter((x) => !x.endsWith('-error'));
    if (ids.length) el.setAttribute('aria-describedby', ids.join(' '));
    else el.removeAttribute('aria-describedby');
  }
  const box = $('.form-error', form);
  if (box) {
    box.hidden = true;
    box.textContent = '';
  }
}

// The element of `form` whose data-path is the longest prefix of `path` (so /pit_laps/1 lands
// on the pit-laps field and /events/forced/0/lap on the events box).
function fieldFor(form, path) {
  let best = null;
  let bestLen = -1;
  for (const el of $$('[data-path]', form)) {
    for (const p of el.getAttribute('data-path').split(' ')) {
      const base = p.replace(/\/$/, '');
      const matches = path === base || path.startsWith(base + '/');
      // Ties go to the later visible element (the custom grid's text over the grid menu).
      if (matches && (base.length > bestLen || (base.length === bestLen && el.offsetParent !== null))) {
        best = el;
        bestLen = base.length;
      }
    }
  }
  return best;
}

function errorText(e, withPath = false) {
  const where = withPath && e.path ? `${e.path.slice(1).replace(/\//g, '.')}: ` : '';
  return `${where}${e.message}${e.limit ? ` (limit: ${e.limit})` : ''}`;
}

// Shows an ApiError (or any error) in `form`: each errors[] entry next to its field, the rest
// in the form's alert box. Returns the first field marked, which gets the focus.
export function showError(form, err) {
  clearErrors(form);
  const problem = err instanceof ApiError ? err.problem : { title: 'Error', detail: String(err.message || err) };
  const unplaced = [];
  let first = null;
  for (const e of problem.errors || []) {
    const field = e.path ? fieldFor(form, e.path) : null;
    if (!field) {
      unplaced.push(errorText(e, true));
      continue;
    }
    const host = field.closest('.field') || field;
    const id = `${field.id || 'f' + Math.random().toString(36).slice(2)}-error`;
    const msg = h('p', { class: 'field-error', id, 'data-error-for': e.path }, errorText(e));
    host.append(msg);
    if (field.matches('input, select, textarea')) {
      field.setAttribute('aria-invalid', 'true');
      const d = field.getAttribute('aria-describedby');
      field.setAttribute('aria-describedby', d ? `${d} ${id}` : id);
    }
    if (!first) first = field;
  }
  const box = $('.form-error', form);
  if (box && (!problem.errors || problem.errors.length === 0 || unplaced.length)) {
    const status = err instanceof ApiError && err.status ? ` (HTTP ${err.status})` : '';
    box.replaceChildren(h('strong', {}, `${problem.title || 'Error'}${status}`));
    if (unplaced.length) {
      box.append(h('ul', {}, unplaced.map((u) => h('li', {}, u))));
      // Race inputs are chosen in Setup: offer the way there.
      if ((problem.errors || []).some((e) => /^\/(maps|track|car|regulations)(\/|$)/.test(e.path || ''))) {
        box.append(h('a', { href: '#setup' }, 'Change the track, car, rules or maps in Setup & maps'));
      }
    } else {
      box.append(`: ${problem.detail || ''}`);
    }
    if (problem.retry_after_s) box.append(` Retry in ${problem.retry_after_s} s.`);
    box.hidden = false;
  }
  if (first && first.focus) first.focus();
  return first;
}

// Runs `work` with the form's submit button disabled and an elapsed-time indicator.
export async function busy(form, indicator, label, work) {
  const buttons = $$('button[type="submit"]', form);
  buttons.forEach((b) => (b.disabled = true));
  form.setAttribute('aria-busy', 'true');
  const t0 = performance.now();
  indicator.hidden = false;
  const tick = () => {
    indicator.textContent = `${label}… ${((performance.now() - t0) / 1000).toFixed(1)} s`;
  };
  tick();
  const timer = setInterval(tick, 200);
  try {
    return await work();
  } finally {
    clearInterval(timer);
    indicator.hidden = true;
    form.removeAttribute('aria-busy');
    buttons.forEach((b) => (b.disabled = false));
  }
}

export function download(name, type, text) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = h('a', { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export function csvOf(header, rows) {
  const cell = (v) => {
    if (v === null || v === undefined) return '';
    const s = String(v);
    return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
  };
  return [header, ...rows].map((r) => r.map(cell).join(',')).join('\n') + '\n';
}

export function table(el, header, rows) {
  el.replaceChildren(
    h('thead', {}, h('tr', {}, header.map((c) => h('th', { scope: 'col' }, c)))),
    h('tbody', {}, rows.map((r) => h('tr', {}, r.map((c) => h('td', {}, c))))),
  );
}

// Editing a field withdraws its error message: it described the value that was sent.
document.addEventListener('input', (ev) => {
  const field = ev.target;
  if (!(field instanceof HTMLElement) || field.getAttribute('aria-invalid') !== 'true') return;
  const host = field.closest('.field') || field.parentElement;
  for (const msg of host.querySelectorAll('.field-error')) msg.remove();
  field.removeAttribute('aria-invalid');
  const ids = (field.getAttribute('aria-describedby') || '').split(' ').filter((x) => x && !x.endsWith('-error'));
  if (ids.length) field.setAttribute('aria-describedby', ids.join(' '));
  else field.removeAttribute('aria-describedby');
});
