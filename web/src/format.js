// SPDX-License-Identifier: Apache-2.0
// How figures and times are written on every page: UTC ISO 8601, arcseconds with
// their unit, and an element builder that never parses text as HTML.

export function iso(unixSeconds) {
  if (unixSeconds === null || unixSeconds === undefined) return '—';
  return new Date(unixSeconds * 1000).toISOString().replace('.000Z', 'Z');
}

export function num(v, digits = 2) {
  return typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '—';
}

// el('td', {class: 'bad', title: '…'}, 'text', child, …): text is always text.
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat(Infinity)) {
    if (c === null || c === undefined) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

// A figure against its limit: the class that colours it, and the text beside it.
export function against(value, limit) {
  if (typeof value !== 'number' || typeof limit !== 'number') return { cls: '', note: '' };
  return { cls: value > limit ? 'over' : 'within', note: `limit ${num(limit)}` };
}
