// Reading a panel the way a user does: from a screenshot of its canvas. Plots draw in a
// worker (an OffscreenCanvas), so the page cannot read their pixels; a screenshot can.
import { PNG } from "pngjs";

export function decodePng(buffer) {
  return PNG.sync.read(buffer);
}

export function hexToRgb(hex) {
  const n = Number.parseInt(hex.replace("#", ""), 16);
  return [(n >> 16) & 255, (n >> 8) & 255, n & 255];
}

/**
 * The colour Foxglove fills scatter points with on a light theme: the line colour with its
 * HSL lightness lowered by 30 points (tinycolor's `darken(30)`).
 */
export function darkened(rgb) {
  const [r, g, b] = rgb.map((c) => c / 255);
  const max = Math.max(r, g, b);
  const min = Math.min(r, g, b);
  let h = 0;
  let s = 0;
  let l = (max + min) / 2;
  if (max !== min) {
    const d = max - min;
    s = l > 0.5 ? d / (2 - max - min) : d / (max + min);
    h = max === r ? (g - b) / d + (g < b ? 6 : 0) : max === g ? (b - r) / d + 2 : (r - g) / d + 4;
    h /= 6;
  }
  l = Math.max(0, l - 0.3);
  const q = l < 0.5 ? l * (1 + s) : l + s - l * s;
  const p = 2 * l - q;
  const hue = (t) => {
    t = (t + 1) % 1;
    if (t < 1 / 6) return p + (q - p) * 6 * t;
    if (t < 1 / 2) return q;
    if (t < 2 / 3) return p + (q - p) * (2 / 3 - t) * 6;
    return p;
  };
  return s === 0 ? [l, l, l].map((c) => Math.round(c * 255)) : [hue(h + 1 / 3), hue(h), hue(h - 1 / 3)].map((c) => Math.round(c * 255));
}

function distance(data, at, rgb) {
  const dr = data[at] - rgb[0];
  const dg = data[at + 1] - rgb[1];
  const db = data[at + 2] - rgb[2];
  return Math.sqrt(dr * dr + dg * dg + db * db);
}

/** A mask of the pixels within `tolerance` of any of `colours`. */
export function mask(png, colours, tolerance) {
  const out = new Uint8Array(png.width * png.height);
  for (let p = 0; p < out.length; p++) {
    if (colours.some((c) => distance(png.data, 4 * p, c) <= tolerance)) out[p] = 1;
  }
  return out;
}

export function count(m) {
  let n = 0;
  for (const v of m) n += v;
  return n;
}

/** Rows of the topmost and bottommost set pixels and the median row, or undefined. */
export function rows(m, width) {
  const ys = [];
  for (let p = 0; p < m.length; p++) if (m[p]) ys.push(Math.floor(p / width));
  if (ys.length === 0) return undefined;
  return { top: ys[0], bottom: ys[ys.length - 1], median: ys[Math.floor(ys.length / 2)] };
}

/**
 * The 8-connected components of a mask, each as { size, width, height }. A scatter is many
 * small components; lines joining the points are a few long ones.
 */
export function components(m, width) {
  const height = m.length / width;
  const seen = new Uint8Array(m.length);
  const out = [];
  const stack = [];
  for (let start = 0; start < m.length; start++) {
    if (!m[start] || seen[start]) continue;
    seen[start] = 1;
    stack.push(start);
    let size = 0;
    let x0 = width;
    let x1 = 0;
    let y0 = height;
    let y1 = 0;
    while (stack.length > 0) {
      const p = stack.pop();
      size++;
      const x = p % width;
      const y = (p - x) / width;
      x0 = Math.min(x0, x);
      x1 = Math.max(x1, x);
      y0 = Math.min(y0, y);
      y1 = Math.max(y1, y);
      for (let dy = -1; dy <= 1; dy++) {
        for (let dx = -1; dx <= 1; dx++) {
          const nx = x + dx;
          const ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
          const q = ny * width + nx;
          if (m[q] && !seen[q]) {
            seen[q] = 1;
            stack.push(q);
          }
        }
      }
    }
    out.push({ size, width: x1 - x0 + 1, height: y1 - y0 + 1 });
  }
  return out;
}

/** Share of the pixels in each colour bucket (channels quantised to 16 levels), largest first. */
export function palette(png) {
  const counts = new Map();
  const total = png.width * png.height;
  for (let p = 0; p < total; p++) {
    const at = 4 * p;
    const key = ((png.data[at] >> 4) << 8) | ((png.data[at + 1] >> 4) << 4) | (png.data[at + 2] >> 4);
    counts.set(key, (counts.get(key) ?? 0) + 1);
  }
  return [...counts.entries()]
    .map(([key, n]) => ({ rgb: [(key >> 8) * 16 + 8, ((key >> 4) & 15) * 16 + 8, (key & 15) * 16 + 8], share: n / total }))
    .sort((a, b) => b.share - a.share);
}

/** The part of a decoded image inside `rect` (CSS pixels at scale 1), as a new image. */
export function crop(png, rect) {
  const x0 = Math.max(0, Math.round(rect.x));
  const y0 = Math.max(0, Math.round(rect.y));
  const width = Math.max(0, Math.min(png.width, Math.round(rect.x + rect.width)) - x0);
  const height = Math.max(0, Math.min(png.height, Math.round(rect.y + rect.height)) - y0);
  const data = new Uint8Array(4 * width * height);
  for (let y = 0; y < height; y++) {
    const from = 4 * ((y0 + y) * png.width + x0);
    data.set(png.data.subarray(from, from + 4 * width), 4 * y * width);
  }
  return { width, height, data };
}

/** Clears the mask inside each of `holes` (rects relative to the mask's origin). */
export function punch(m, width, holes) {
  const height = m.length / width;
  for (const h of holes) {
    for (let y = Math.max(0, Math.floor(h.y)); y < Math.min(height, Math.ceil(h.y + h.height)); y++) {
      for (let x = Math.max(0, Math.floor(h.x)); x < Math.min(width, Math.ceil(h.x + h.width)); x++) {
        m[y * width + x] = 0;
      }
    }
  }
  return m;
}

/** Google's polynomial fit of the turbo colour map, the map Foxglove's 3D panel draws. */
export function turbo(t) {
  const x = Math.max(0, Math.min(1, t));
  const r = 0.13572138 + x * (4.6153926 + x * (-42.66032258 + x * (132.13108234 + x * (-152.94239396 + x * 59.28637943))));
  const g = 0.09140261 + x * (2.19418839 + x * (4.84296658 + x * (-14.18503333 + x * (4.27729857 + x * 2.82956604))));
  const b = 0.1066733 + x * (12.64194608 + x * (-60.58204836 + x * (110.36276771 + x * (-89.90310912 + x * 27.34824973))));
  return [r, g, b].map((c) => Math.round(255 * Math.max(0, Math.min(1, c))));
}
