// The console's entry: one page per URL, so that a link to an orbit or an alert can be
// pasted into a report. The daemon answers every console URL with index.html.

import 'uplot/dist/uPlot.min.css';
import './style.css';
import { alertPage, alertsPage } from './alerts.js';
import { setToken } from './api.js';
import { el } from './format.js';
import { linksPage } from './links.js';
import { orbitPage } from './orbit.js';
import { overview } from './overview.js';

const ROUTES = [
  [/^\/$/, 'overview', (main) => overview(main)],
  [/^\/orbits\/(\d+)$/, 'overview', (main, m) => orbitPage(main, Number(m[1]))],
  [/^\/alerts$/, 'alerts', (main) => alertsPage(main)],
  [/^\/alerts\/(\d+)$/, 'alerts', (main, m) => alertPage(main, Number(m[1]))],
  [/^\/links$/, 'links', (main) => linksPage(main)],
];

// This daemon wants a token for reads too: ask for it, keep it for the tab's session.
function tokenPrompt() {
  const input = el('input', { type: 'password', placeholder: 'token', 'aria-label': 'token', autocomplete: 'off' });
  const form = el('form', { class: 'actions' }, 'Token ', input, el('button', { type: 'submit' }, 'use'));
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    setToken(input.value.trim());
    route();
  });
  return form;
}

async function route() {
  const main = document.getElementById('page');
  for (const [pattern, nav, page] of ROUTES) {
    const m = location.pathname.match(pattern);
    if (!m) continue;
    for (const a of document.querySelectorAll('nav a')) {
      a.classList.toggle('current', a.dataset.page === nav);
    }
    try {
      await page(main, m);
      // Ready once the page's first frame is painted; drawn-ms is when, counted from the
      // navigation's start (the browser test reports it).
      requestAnimationFrame(() => setTimeout(() => {
        document.body.dataset.drawnMs = String(Math.round(performance.now()));
        document.body.dataset.ready = 'yes';  // the browser test waits for this
      }));
    } catch (e) {
      main.replaceChildren(el('h1', {}, 'Cannot show this page'), el('p', { class: 'over', role: 'alert' }, e.message));
      if (e.status === 401) main.append(tokenPrompt());
      document.body.dataset.ready = 'error';
    }
    return;
  }
  main.replaceChildren(el('h1', {}, 'No such page'), el('p', {}, el('a', { href: '/' }, 'Overview')));
  document.body.dataset.ready = 'error';
}

addEventListener('popstate', route);
route();
