// The dashboard's entry: view switching (buttons, #hash, keyboard arrows on the tab bar) and
// each view's setup. Everything it shows comes from the public API (/v1, same origin).
import { $, $$ } from './dom.js';
import { setToken, getToken } from './api.js';
import { initSetup } from './setup.js';
import { initPlan } from './plan.js';
import { initSweep } from './sweep.js';
import { initLive } from './live.js';
import { initLap, openLap } from './lap.js';
import { initDirect } from './direct.js';
import { onChange } from './state.js';

const views = ['setup', 'plan', 'sweep', 'live', 'lap', 'direct'];

function show(name, focus = false) {
  if (!views.includes(name)) name = 'setup';
  for (const section of $$('.view')) section.hidden = section.dataset.view !== name;
  for (const b of $$('#tabs button')) {
    const on = b.dataset.view === name;
    if (on) b.setAttribute('aria-current', 'page');
    else b.removeAttribute('aria-current');
  }
  if (location.hash !== `#${name}`) history.replaceState(null, '', `#${name}`);
  if (focus) $(`#h-${name}`).focus();
}

function initTabs() {
  const buttons = $$('#tabs button');
  buttons.forEach((b, i) => {
    b.addEventListener('click', () => show(b.dataset.view, true));
    b.addEventListener('keydown', (e) => {
      const step = { ArrowRight: 1, ArrowLeft: -1 }[e.key];
      if (!step) return;
      e.preventDefault();
      buttons[(i + step + buttons.length) % buttons.length].focus();
    });
  });
  window.addEventListener('hashchange', () => show(location.hash.slice(1)));
  show(location.hash.slice(1) || 'setup');
}

function initContext() {
  onChange((s) => {
    const maps = Object.entries(s.maps).filter(([, v]) => v).map(([k, v]) => `${k.replace('_', '-')} ${v.slice(0, 8)}`);
    $('#context').textContent = [s.track, s.car, s.regulations].filter(Boolean).join(' · ') + (maps.length ? ` · maps: ${maps.join(', ')}` : '');
  });
  const token = $('#api-token');
  token.value = getToken();
  token.addEventListener('change', () => setToken(token.value.trim()));
  $('#token-form').addEventListener('submit', (e) => {
    e.preventDefault();
    setToken(token.value.trim());
  });
}

initContext();
initTabs();
initSetup();
initPlan((lap, source) => {
  openLap(lap, source);
  show('lap', true);
});
initSweep();
initLive();
initLap();
initDirect();
document.documentElement.dataset.ready = 'true';
