// SPDX-License-Identifier: Apache-2.0
// The daemon's JSON API, from the page's own origin (docs/operations.md, "The API").

export class ApiError extends Error {
  constructor(status, message, candidates) {
    super(message);
    this.status = status;
    this.candidates = candidates;  // a 409's orbits of one number, each with its ref
  }
}

// The mission the page shows: its URL's ?mission=, or '' for the daemon's own (a
// store may hold several satellites; GET /api/v1/missions lists them).
export function mission() {
  return new URLSearchParams(location.search).get('mission') ?? '';
}

// A path of the API or of the console with the page's mission, so that every request
// and every link of the page stays on it.
export function withMission(path) {
  const m = mission();
  if (!m || /[?&]mission=/.test(path)) return path;
  return `${path}${path.includes('?') ? '&' : '?'}mission=${encodeURIComponent(m)}`;
}

// What a page says for an empty link list: the links of a daemon are its own mission's,
// so another mission's page has none.
export function noLinks() {
  return mission() ? `No link of ${mission()} is configured on this daemon.` : 'No link is configured.';
}

// GET or POST a path of the API, for the page's mission, with the session's token, if
// any (a daemon whose config sets tokens_for_reads wants one for reads too); the parsed
// JSON, or an ApiError with the API's message.
export async function api(path, { method = 'GET', body } = {}) {
  const headers = {};
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  if (token()) headers.Authorization = `Bearer ${token()}`;
  const res = await fetch(withMission(path), {
    method,
    headers,
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await res.text();
  let json = null;
  try {
    json = text ? JSON.parse(text) : null;
  } catch {
    throw new ApiError(res.status, `${path}: not JSON (HTTP ${res.status})`);
  }
  if (!res.ok) {
    throw new ApiError(res.status, json?.error?.message ?? `${path}: HTTP ${res.status}`,
                       json?.error?.candidates);
  }
  return json;
}

// Every page of a cursor-paged list: `key` is the list's name in the answer.
export async function all(path, key, max = 100000) {
  const out = [];
  let cursor = null;
  do {
    const sep = path.includes('?') ? '&' : '?';
    const page = await api(cursor ? `${path}${sep}cursor=${encodeURIComponent(cursor)}` : path);
    out.push(...page[key]);
    cursor = page.next_cursor;
  } while (cursor && out.length < max);
  return out;
}

// A download link of the API's CSV: a plain link, but where the session has a token
// (the daemon may want one for reads) the file is fetched with it and saved from
// memory, since a link cannot send an Authorization header.
export function csvLink(a) {
  a.addEventListener('click', async (e) => {
    if (!token()) return;
    e.preventDefault();
    const res = await fetch(a.href, { headers: { Authorization: `Bearer ${token()}` } });
    if (!res.ok) return;
    const url = URL.createObjectURL(await res.blob());
    const save = Object.assign(document.createElement('a'), { href: url, download: a.download });
    save.click();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  });
  return a;
}

// The operator's token for writes, kept in this browser's session only.
export function token() {
  return sessionStorage.getItem('staracc-token') ?? '';
}
export function setToken(t) {
  if (t) sessionStorage.setItem('staracc-token', t);
  else sessionStorage.removeItem('staracc-token');
}
