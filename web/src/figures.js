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

// What sits at a catalogue pointer ({unit} and {axis} in it, RFC 6901) of a result.
function at(result, pointer, unit, axis) {
  const key = unit.replaceAll('~', '~0').replaceAll('/', '~1');
  let here = result;
  for (const k of pointer.replace('{unit}', key).replace('{axis}', axis).split('/').slice(1)) {
    here = here?.[k.replaceAll('~1', '/').replaceAll('~0', '~')];
  }
  return here;
}

// A figure of a result at its place (the entry's json_pointer).
export function figureAt(result, figure, unit = '', axis = '') {
  return at(result, figure.json_pointer, unit, axis);
}

// Its 95 % interval {lower, upper, effective_samples} (the entry's interval_pointer),
// or undefined for a figure without one.
export function intervalAt(result, figure, unit = '', axis = '') {
  return figure.interval_pointer ? at(result, figure.interval_pointer, unit, axis) : undefined;
}

// "3.85–4.11", or "≤ 2.70" for an interval whose lower bound is 0: a figure not shown
// to be above 0, whose upper bound is what the data can say of it.
export function rangeText(interval) {
  if (!interval) return '';
  return interval.lower > 0 ? `${num(interval.lower)}–${num(interval.upper)}` : `≤ ${num(interval.upper)}`;
}

// The limit of `rule` on `axis` ("" for a rule without axes), when the rule is on.
export function limitOf(rules, rule, axis = '') {
  const r = rules.find((x) => x.name === rule);
  if (!r || !r.enabled) return undefined;
  const t = r.thresholds[axis] ?? r.thresholds[''];
  return t?.limit;
}

// How a figure stands against its limit, its interval considered: over or within
// only where the whole interval is (or, without an interval, the value is);
// 'uncertain' where the limit lies inside the interval; 'bounded', never green, where
// the figure is only an upper bound (no value, or an interval from 0).
export function standing(value, limit, interval) {
  const a = against(value ?? interval?.upper, limit);
  if (!interval) return value == null ? { cls: '', note: '' } : a;
  if (value == null || !(interval.lower > 0)) return { cls: 'bounded', note: a.note };
  if (typeof limit !== 'number' || interval.upper < limit || interval.lower > limit) return a;
  return { cls: 'uncertain', note: a.note };
}

// A table cell of a figure, coloured against its limit (standing), with its 95 %
// interval under it (`showRange`; the orbit list keeps it to the tooltip) and the limit
// and the interval's effective samples in its tooltip. A figure that is only an upper
// bound shows "≤ upper" as its value.
export function figureCell(value, limit, interval, showRange = true) {
  const a = standing(value, limit, interval);
  const notes = [a.note];
  if (interval) {
    const from = interval.effective_samples ? ` from ${Math.round(interval.effective_samples)} effective samples` : '';
    notes.push(`95 % interval ${rangeText(interval)}${from}`);
    if (typeof limit === 'number' && interval.lower <= limit && limit <= interval.upper) {
      notes.push('the limit is inside the interval');
    }
    if (value == null) notes.push('not shown above 0: only its upper bound is a figure');
  }
  const title = notes.filter(Boolean).join('; ');
  const shown = value == null && interval ? `≤ ${num(interval.upper)}` : num(value);
  return el('td', { class: `num ${a.cls}`, title: title || undefined },
    el('span', { class: 'value' }, shown),
    interval && showRange && value != null ? el('span', { class: 'range' }, rangeText(interval)) : '');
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
