// SPDX-License-Identifier: Apache-2.0
// Alerts: the list by state, severity, unit, rule and orbit; an alert's detail with
// its history and deliveries; acknowledge, shelve and unshelve, one or several at once,
// with the operator's token (kept for this browser session only).

import { all, api, csvLink, setToken, token, withMission } from './api.js';
import { el, num } from './format.js';

const STATES = ['active', 'open', 'acknowledged', 'shelved', 'cleared'];

function tokenForm() {
  const input = el('input', { type: 'password', id: 'token', placeholder: 'operator token',
                              value: token(), autocomplete: 'off', 'aria-label': 'operator token' });
  input.addEventListener('change', () => setToken(input.value.trim()));
  return el('label', { class: 'token' }, 'Token ', input);
}

async function act(ids, action, comment, extra = {}) {
  const errors = [];
  for (const id of ids) {
    try {
      await api(`/api/v1/alerts/${id}/${action}`, { method: 'POST', body: { comment, ...extra } });
    } catch (e) {
      errors.push(`alert ${id}: ${e.message}`);
    }
  }
  return errors;
}

function actions(selected, reload) {
  const comment = el('input', { type: 'text', id: 'comment', placeholder: 'comment', 'aria-label': 'comment' });
  const hours = el('input', { type: 'number', id: 'shelve-hours', min: '0', step: '0.5', value: '4',
                              'aria-label': 'shelve for hours' });
  const status = el('span', { class: 'status', id: 'action-status' });
  const run = async (action, extra) => {
    const ids = selected();
    if (!ids.length) {
      status.textContent = 'Select alerts first.';
      return;
    }
    status.textContent = 'Working…';
    const errors = await act(ids, action, comment.value, extra);
    status.textContent = errors.length ? errors.join('; ') : `${action}: ${ids.length} alert(s) done`;
    status.className = errors.length ? 'status over' : 'status within';
    if (!errors.length) await reload();
  };
  return el('div', { class: 'actions' }, tokenForm(), comment,
    el('button', { type: 'button', id: 'ack', onclick: () => run('ack') }, 'Acknowledge'),
    ' shelve for ', hours, ' h ',
    el('button', { type: 'button', id: 'shelve', onclick: () => run('shelve', { duration_s: Number(hours.value) * 3600 }) }, 'Shelve'),
    el('button', { type: 'button', id: 'unshelve', onclick: () => run('shelve', { duration_s: 0 }) }, 'Unshelve'),
    status);
}

function filters(params, apply) {
  const state = el('select', { name: 'state' }, STATES.map((s) => el('option', { value: s, selected: params.get('state') === s }, s)));
  const severity = el('select', { name: 'severity' }, ['', 'warning', 'critical'].map((s) =>
    el('option', { value: s, selected: (params.get('severity') ?? '') === s }, s || 'any severity')));
  const text = (name, label) => el('input', { type: 'text', name, placeholder: label, value: params.get(name) ?? '', 'aria-label': label });
  const unit = text('unit', 'unit'), rule = text('rule', 'rule'), orbit = text('orbit', 'orbit');
  const form = el('form', { class: 'filters' }, state, severity, unit, rule, orbit, el('button', { type: 'submit' }, 'filter'));
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    const q = new URLSearchParams();
    for (const f of [state, severity, unit, rule, orbit]) if (f.value) q.set(f.name, f.value);
    apply(q);
  });
  return form;
}

export async function alertsPage(main) {
  const params = new URLSearchParams(location.search);
  if (!params.get('state')) params.set('state', 'active');
  const list = el('div', { id: 'alert-list' });
  let filter = '';
  for (const k of ['state', 'severity', 'unit', 'rule', 'orbit']) {
    if (params.get(k)) filter += `&${k}=${encodeURIComponent(params.get(k))}`;
  }
  const csv = csvLink(el('a', { id: 'alerts-csv', download: 'staracc-alerts.csv',
                                href: `/api/v1/alerts?format=csv&limit=10000${filter}` },
    'these alerts with their history as CSV'));
  const load = async () => {
    const q = `/api/v1/alerts?limit=1000${filter}`;
    const alerts = await all(q, 'alerts', 5000);
    const boxes = [];
    list.replaceChildren(alerts.length ? el('table', { class: 'plain', id: 'alerts' },
      el('thead', {}, el('tr', {}, el('th', {}, el('input', { type: 'checkbox', 'aria-label': 'select all',
        onchange: (e) => boxes.forEach((b) => { b.checked = e.target.checked; }) })),
      ['id', 'severity', 'state', 'rule', 'subject', 'last value', 'limit', 'orbits', 'opened (UTC)', 'message'].map((t) => el('th', {}, t)))),
      el('tbody', {}, alerts.map((a) => {
        const box = el('input', { type: 'checkbox', value: a.id, 'aria-label': `select alert ${a.id}` });
        boxes.push(box);
        return el('tr', { class: `sev-${a.severity}`, 'data-id': a.id }, el('td', {}, box),
          el('td', {}, el('a', { href: `/alerts/${a.id}` }, a.id)), el('td', {}, a.severity), el('td', {}, a.state),
          el('td', {}, a.rule), el('td', {}, a.subject), el('td', { class: 'num' }, num(a.last_value)),
          el('td', { class: 'num' }, num(a.limit)),
          el('td', {}, a.first_orbit_id ? el('a', { href: `/orbits/@${a.first_orbit_id}` }, a.first_orbit) : '—',
            a.last_orbit_id && a.last_orbit_id !== a.first_orbit_id ? ['–', el('a', { href: `/orbits/@${a.last_orbit_id}` }, a.last_orbit)] : ''),
          el('td', {}, a.opened_at), el('td', {}, a.message));
      }))) : el('p', { class: 'muted' }, 'No alert matches.'));
    list.selected = () => boxes.filter((b) => b.checked).map((b) => Number(b.value));
  };
  main.replaceChildren(el('h1', {}, 'Alerts'),
    filters(params, (q) => { history.pushState(null, '', withMission(`/alerts?${q}`)); alertsPage(main); }),
    actions(() => list.selected?.() ?? [], load), list, el('p', {}, 'Download ', csv, '.'));
  await load();
}

export async function alertPage(main, id) {
  const d = await api(`/api/v1/alerts/${id}`);
  const a = d.alert;
  const load = () => alertPage(main, id);
  main.replaceChildren(el('h1', {}, `Alert ${a.id}: ${a.rule} ${a.subject}`),
    el('p', { class: `sev-${a.severity}` }, a.message),
    el('table', { class: 'plain kv' }, el('tbody', {}, [
      ['state', a.state], ['severity', a.severity], ['opened (UTC)', a.opened_at],
      ['last value / peak / limit', `${num(a.last_value)} / ${num(a.peak_value)} / ${num(a.limit)}`],
      ['orbits', `${a.first_orbit ?? '—'} to ${a.last_orbit ?? '—'}`],
      ['acknowledged', a.ack ? `${a.ack.by} at ${a.ack.at}: ${a.ack.comment ?? ''}` : 'no'],
      ['shelved', a.shelved ? `until ${a.shelved.until} by ${a.shelved.by}` : 'no'],
      ['cleared (UTC)', a.cleared_at ?? '—']].map(([k, v]) => el('tr', {}, el('th', {}, k), el('td', { id: `alert-${k.split(' ')[0]}` }, v))))),
    actions(() => [a.id], load),
    el('h2', {}, 'History'),
    el('table', { class: 'plain', id: 'history' },
      el('thead', {}, el('tr', {}, ['at (UTC)', 'event', 'severity', 'value', 'orbit', 'by', 'comment'].map((t) => el('th', {}, t)))),
      el('tbody', {}, d.history.map((e) => el('tr', {}, el('td', {}, e.at), el('td', {}, e.kind),
        el('td', {}, e.severity ?? ''), el('td', { class: 'num' }, num(e.value)),
        el('td', {}, e.orbit ?? ''), el('td', {}, e.by ?? ''), el('td', {}, e.comment ?? ''))))),
    el('h2', {}, 'Deliveries'),
    d.deliveries.length ? el('table', { class: 'plain' },
      el('thead', {}, el('tr', {}, ['url', 'event', 'state', 'attempts', 'last error'].map((t) => el('th', {}, t)))),
      el('tbody', {}, d.deliveries.map((x) => el('tr', {}, el('td', {}, x.url), el('td', {}, x.event ?? ''),
        el('td', {}, x.state), el('td', { class: 'num' }, x.attempts), el('td', {}, x.last_error ?? ''))))) :
      el('p', { class: 'muted' }, 'No webhook delivery.'));
}
