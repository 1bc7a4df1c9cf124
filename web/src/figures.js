// SPDX-License-Identifier: Apache-2.0
// The figures of an orbit's result the console shows, from the daemon's one catalogue
// of them (GET /api/v1/figures), each with the alert rule that holds its limit
// (GET /api/v1/alert-rules), by unit and axis.

import { api } from './api.js';
import { against, el, num } from './format.js';

export const AXES = ['x', 'y', 'z'];

// The figures the orbit list shows, fetched once a page load: each unit's and the
// pair's, as [key in the list's headline, title, alert rule, the catalogue's entry].
let listed;
export function listedFigures() {
  listed ??= api('/api/v1/figures').then(({ figures }) => {
    const row = (f) => [f.list_key, f.title, f.rule, f];
    const shown = figures.filter((f) => f.list_key);
    return { unit: shown.filter((f) => f.scope !== 'pair').map(row),
             pair: shown.filter((f) => f.scope === 'pair').map(row) };
  }, (e) => {
    listed = undefined;  // asked again on the next page
    throw e;
  });
  return listed;
}

// A figure of a result at its place (the entry's json_pointer, RFC 6901).
export function figureAt(result, figure, unit = '', axis = '') {
  const key = unit.replaceAll('~', '~0').replaceAll('/', '~1');
  const pointer = figure.json_pointer.replace('{unit}', key).replace('{axis}', axis);
  let at = result;
  for (const k of pointer.split('/').slice(1)) at = at?.[k.replaceAll('~1', '/').replaceAll('~0', '~')];
  return at;
}

// The limit of `rule` on `axis` ("" for a rule without axes), when the rule is on.
export function limitOf(rules, rule, axis = '') {
  const r = rules.find((x) => x.name === rule);
  if (!r || !r.enabled) return undefined;
  const t = r.thresholds[axis] ?? r.thresholds[''];
  return t?.limit;
}

// A table cell of a figure, coloured against its limit, the limit in its tooltip.
export function figureCell(value, limit) {
  const a = against(value, limit);
  return el('td', { class: `num ${a.cls}`, title: a.note || undefined }, num(value));
}

// The head of a per-axis figure table: each figure's title over its axes, and a row of
// the limits.
export function figureHead(rules, figures, lead) {
  const top = el('tr', {}, lead.map((t) => el('th', { rowspan: 3 }, t)),
    figures.map(([, title]) => el('th', { colspan: 3 }, title)));
  const axes = el('tr', {}, figures.map(() => AXES.map((a) => el('th', {}, a))));
  const limits = el('tr', { class: 'limits' }, figures.map(([, , rule]) =>
    AXES.map((a) => el('th', { class: 'num' }, num(limitOf(rules, rule, a), 1)))));
  return el('thead', {}, top, axes, limits);
}
