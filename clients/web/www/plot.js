// SPDX-License-Identifier: MIT
// A strip chart of chosen joint angles (degrees) over the last seconds, on a 2D canvas.
const PALETTE = ['#4aa3ff', '#ffa726', '#5ec16a', '#e05cff', '#ff5577', '#40e0d0', '#f0e442', '#b0b8c0'];
const KEEP_S = 30;

export class JointPlot {
  constructor(canvas, legend) {
    this.canvas = canvas;
    this.legend = legend;
    this.samples = []; // { t (s, page clock), angles: { line: [roll, pitch, yaw] (rad) } }
  }

  /**
   * Records joint angles at page time t (s): `angles` maps a line's key to [roll, pitch, yaw] (rad), made
   * with Object.create(null) (its keys hold names from the network: "__proto__" is just a name). One
   * actor's frame: the other actors' lines are not in it.
   */
  push(t, angles) {
    this.samples.push({ t, angles });
    while (this.samples.length && this.samples[0].t < t - KEEP_S) this.samples.shift();
  }

  /**
   * Draws `component` (0 roll, 1 pitch, 2 yaw) of each line in `names` over the last `windowS` s, named in
   * the legend by `labelOf(name)`.
   */
  draw(names, component, windowS, now, labelOf) {
    const c = this.canvas;
    const w = (c.width = c.clientWidth * devicePixelRatio);
    const h = (c.height = c.clientHeight * devicePixelRatio);
    const g = c.getContext('2d');
    g.clearRect(0, 0, w, h);
    const left = 40 * devicePixelRatio;
    const x = (t) => left + ((t - (now - windowS)) / windowS) * (w - left);
    const visible = this.samples.filter((s) => s.t >= now - windowS);
    let lo = -10;
    let hi = 10;
    for (const s of visible) {
      for (const n of names) {
        const a = s.angles[n];
        if (!a) continue;
        const deg = (a[component] * 180) / Math.PI;
        lo = Math.min(lo, deg);
        hi = Math.max(hi, deg);
      }
    }
    const pad = (hi - lo) * 0.08;
    lo -= pad;
    hi += pad;
    const y = (deg) => h - ((deg - lo) / (hi - lo)) * h;
    g.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
    g.fillStyle = '#8a96a3';
    g.strokeStyle = '#2a3039';
    g.lineWidth = 1;
    const step = niceStep((hi - lo) / 4);
    for (let v = Math.ceil(lo / step) * step; v <= hi; v += step) {
      g.beginPath();
      g.moveTo(left, y(v));
      g.lineTo(w, y(v));
      g.stroke();
      g.fillText(`${Math.round(v)}°`, 2, y(v) + 4);
    }
    g.lineWidth = 1.5 * devicePixelRatio;
    names.forEach((n, i) => {
      g.strokeStyle = PALETTE[i % PALETTE.length];
      g.beginPath();
      let pen = false;
      for (const s of visible) {
        const a = s.angles[n];
        if (!a) continue; // another actor's frame
        if (!Number.isFinite(a[component])) {
          pen = false;
          continue;
        }
        const px = x(s.t);
        const py = y((a[component] * 180) / Math.PI);
        if (pen) g.lineTo(px, py);
        else g.moveTo(px, py);
        pen = true;
      }
      g.stroke();
    });
    this.legend.replaceChildren(
      ...names.map((n, i) => {
        const span = document.createElement('span');
        span.style.color = PALETTE[i % PALETTE.length];
        span.textContent = labelOf(n);
        return span;
      }));
  }
}

function niceStep(raw) {
  const p = 10 ** Math.floor(Math.log10(Math.max(raw, 1e-9)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}
