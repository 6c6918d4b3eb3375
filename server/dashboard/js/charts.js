// Line charts on uPlot (vendored from npm by scripts/install-dashboard.sh). One chart per
// panel, x shared within a view; charts follow their container's width.
import uPlot from '/dashboard/vendor/uPlot.esm.js';
import { h } from './dom.js';

export const colors = {
  optimal: '#d6262b',
  heuristic: '#1f6fb5',
  original: '#7a7a7a',
  updated: '#d6262b',
  measured: '#0f8a4b',
  extra: ['#d6262b', '#1f6fb5', '#0f8a4b', '#b76e00', '#7b3fa0'],
};

// Vertical lines at x values (pit stops dashed), shaded x ranges (safety car, overtakes).
function markersPlugin(lines = [], bands = []) {
  return {
    hooks: {
      drawAxes: [
        (u) => {
          const { ctx } = u;
          const { top, height } = u.bbox;
          ctx.save();
          ctx.fillStyle = 'rgba(120,120,120,0.13)';
          for (const [a, b] of bands) {
            const x0 = u.valToPos(a, 'x', true);
            const x1 = u.valToPos(b, 'x', true);
            ctx.fillRect(Math.min(x0, x1), top, Math.abs(x1 - x0), height);
          }
          ctx.lineWidth = 1.5 * devicePixelRatio;
          for (const line of lines) {
            // A number: a pit stop (grey, dashed); {x, color, dash}: any other marker.
            const { x, color = 'rgba(60,60,60,0.6)', dash = [5, 4] } = typeof line === 'number' ? { x: line } : line;
            ctx.strokeStyle = color;
            ctx.setLineDash(dash);
            const px = Math.round(u.valToPos(x, 'x', true));
            ctx.beginPath();
            ctx.moveTo(px, top);
            ctx.lineTo(px, top + height);
            ctx.stroke();
          }
          ctx.restore();
        },
      ],
    },
  };
}

const charts = new WeakMap();
const observer = new ResizeObserver((entries) => {
  for (const e of entries) {
    const u = charts.get(e.target);
    const w = Math.floor(e.contentRect.width);
    if (u && w > 0 && Math.abs(u.width - w) > 1) u.setSize({ width: w, height: u.height });
  }
});

// panel: { id, title, xLabel, yLabel, x: [...], series: [{label, values, color, dash, points,
// line}], lines, bands, height }. Returns the panel's element (appended to `parent`).
export function linePanel(parent, panel) {
  const fig = h('figure', { class: 'panel', id: `chart-${panel.id}`, 'data-panel': panel.id });
  const cap = h('figcaption', {}, panel.title);
  const plot = h('div', { class: 'plot', role: 'img', 'aria-label': `${panel.title}: ${panel.series.map((s) => s.label).join(', ')} against ${panel.xLabel}` });
  fig.append(cap, plot);
  parent.append(fig);
  const width = Math.max(280, Math.floor(parent.clientWidth / (parent.classList.contains('single') ? 1 : 2)) - 24);
  const opts = {
    width: plot.clientWidth || width,
    height: panel.height || 220,
    legend: { live: true },
    cursor: { sync: panel.sync ? { key: panel.sync } : undefined },
    scales: { x: { time: false } },
    axes: [
      { label: panel.xLabel, stroke: '#444', grid: { stroke: '#e6e6e6' } },
      { label: panel.yLabel, stroke: '#444', grid: { stroke: '#e6e6e6' }, size: 64 },
    ],
    series: [
      { label: panel.xLabel, value: (u, v) => (v == null ? '–' : +v.toFixed(3)) },
      ...panel.series.map((s) => ({
        label: s.label,
        stroke: s.color,
        width: s.width || 2,
        dash: s.dash,
        show: s.show !== false,
        spanGaps: false,
        points: s.points
          ? { show: true, size: s.points, fill: s.color, stroke: s.color }
          : { show: panel.x.length <= 80, size: 4 },
        paths: s.line === false ? () => null : undefined,
        value: (u, v) => (v == null ? '–' : +v.toFixed(s.digits ?? 3)),
      })),
    ],
    plugins: [markersPlugin(panel.lines, panel.bands)],
  };
  const data = [panel.x, ...panel.series.map((s) => s.values)];
  const u = new uPlot(opts, data, plot);
  charts.set(plot, u);
  observer.observe(plot);
  fig.uplot = u;
  return fig;
}

export function clearCharts(parent) {
  for (const plot of parent.querySelectorAll('.plot')) {
    const u = charts.get(plot);
    observer.unobserve(plot);
    if (u) u.destroy();
  }
  parent.replaceChildren();
}

// Shows or hides the series labelled `label` in every chart of `parent`.
export function showSeries(parent, label, show) {
  for (const plot of parent.querySelectorAll('.plot')) {
    const u = charts.get(plot);
    if (!u) continue;
    u.series.forEach((s, i) => {
      if (i > 0 && s.label === label) u.setSeries(i, { show });
    });
  }
}
