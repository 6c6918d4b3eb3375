// The dashboard's only door to Pitwall: the public REST API (openapi.yaml), same origin.
// Every non-2xx answer becomes an ApiError carrying the RFC 9457 problem document, whose
// errors[].path (JSON pointers into the request) the forms show next to their fields.

export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem;
  }
}

let token = sessionStorage.getItem('pitwall-token') || '';
export function setToken(t) {
  token = t;
  if (t) sessionStorage.setItem('pitwall-token', t);
  else sessionStorage.removeItem('pitwall-token');
}
export function getToken() {
  return token;
}

async function request(method, path, body, { signal } = {}) {
  const headers = { Accept: 'application/json, application/problem+json' };
  const init = { method, headers, signal };
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  if (token && method !== 'GET') headers.Authorization = `Bearer ${token}`;
  let res;
  try {
    res = await fetch(path, init);
  } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new ApiError(0, { title: 'The server cannot be reached', detail: String(e.message || e) });
  }
  const text = await res.text();
  let doc = null;
  try {
    doc = text ? JSON.parse(text) : null;
  } catch {
    doc = null;
  }
  if (!res.ok) {
    const problem = doc && typeof doc === 'object' ? doc : { title: `HTTP ${res.status}`, detail: text.slice(0, 300) };
    const retry = res.headers.get('Retry-After');
    if (retry) problem.retry_after_s = Number(retry);
    throw new ApiError(res.status, problem);
  }
  return { status: res.status, body: doc };
}

export const api = {
  get: (path, opts) => request('GET', path, undefined, opts).then((r) => r.body),
  post: (path, body, opts) => request('POST', path, body ?? {}, opts),
};

// Job progress: server-sent events (GET /v1/jobs/{id}/events, "progress" then "done"), or
// polling GET /v1/jobs/{id} once a second when the event stream is not available.
export function watchJob(id, onUpdate) {
  let stopped = false;
  let source = null;
  let timer = null;
  const finished = (job) => ['succeeded', 'failed', 'cancelled'].includes(job.state);
  const deliver = (job) => {
    if (stopped) return;
    onUpdate(job);
    if (finished(job)) stop();
  };
  const poll = async () => {
    if (stopped) return;
    try {
      deliver(await api.get(`/v1/jobs/${id}`));
    } catch (e) {
      onUpdate(null, e);
    }
    if (!stopped) timer = setTimeout(poll, 1000);
  };
  const stop = () => {
    stopped = true;
    if (source) source.close();
    if (timer) clearTimeout(timer);
  };
  if (typeof EventSource === 'function') {
    source = new EventSource(`/v1/jobs/${id}/events`);
    const onEvent = (ev) => {
      try {
        deliver(JSON.parse(ev.data));
      } catch {
        /* a keep-alive or partial line: ignore */
      }
    };
    source.addEventListener('progress', onEvent);
    source.addEventListener('done', onEvent);
    source.onerror = () => {
      // The stream ended or never opened: fall back to polling (which also sees "done").
      if (stopped) return;
      source.close();
      source = null;
      poll();
    };
  } else {
    poll();
  }
  return { stop, mode: () => (source ? 'events' : 'polling') };
}
