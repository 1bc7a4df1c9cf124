// SPDX-License-Identifier: Apache-2.0
// The figures of an orbit's result the console shows, each with the alert rule that
// holds its limit (GET /api/v1/alert-rules), by unit and axis.

import { against, el, num } from './format.js';

export const AXES = ['x', 'y', 'z'];

// [key in a unit's result, title, alert rule]
export const UNIT_FIGURES = [
  ['nea', 'NEA 3σ', 'nea'],
  ['nea_white', 'NEA white 3σ', 'nea_white'],
  ['nea_detrended', 'NEA detrended 3σ', 'nea_detrended'],
  ['total', 'total 3σ', 'total'],
  ['lsfe', 'LSFE 3σ', 'lsfe'],
];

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
