// plproto.mjs - a small, independent encoder of the span protocol for the
// firmware tests, written from include/pl_proto.h (not from the
// host's encoder), and the model of what the panel must show (the board's
// crop/centre rule from docs/firmware.md).
import { crc32 } from '../../firmware/emu/crc32.mjs';

export const T = { FRAME_BEGIN: 1, LINE: 2, SPAN: 3, FRAME_END: 4 };
export const FMT = { RGB565: 0, RGB888: 1 };

const le = (n, bytes) => Array.from({ length: bytes }, (_, i) => (n >>> (8 * i)) & 0xff);
export const msg = (type, payload) => [0x50, 0x4c, type, 0, ...le(payload.length, 4), ...payload];

export const to565 = (r, g, b) => ((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3);
export const bg565 = (rgb) => to565((rgb >> 16) & 0xff, (rgb >> 8) & 0xff, rgb & 0xff);

// A frame: {frame, width, height, format, background 0xRRGGBB, lines: [{y, spans: [{x, px: [...]}]}]}
// where px are RGB565 numbers (RGB565) or [r, g, b] (RGB888).
export function frameShown(f) {
  const bpp = f.format === FMT.RGB888 ? 3 : 2;
  const img = new Uint8Array(f.width * f.height * bpp);
  const put = (i, p) => {
    if (bpp === 2) { img[i * 2] = p & 0xff; img[i * 2 + 1] = p >> 8; }
    else { img[i * 3] = p[0]; img[i * 3 + 1] = p[1]; img[i * 3 + 2] = p[2]; }
  };
  const bg = bpp === 2 ? bg565(f.background) : [(f.background >> 16) & 0xff, (f.background >> 8) & 0xff, f.background & 0xff];
  for (let i = 0; i < f.width * f.height; i++) put(i, bg);
  for (const l of f.lines) for (const s of l.spans) s.px.forEach((p, k) => put(l.y * f.width + s.x + k, p));
  return img;
}

export function encodeFrame(f, { crc } = {}) {
  const out = [];
  out.push(...msg(T.FRAME_BEGIN, [...le(f.frame, 4), ...le(f.width, 2), ...le(f.height, 2), f.format, 0, 0, 0, ...le(f.background, 4)]));
  for (const l of f.lines) {
    out.push(...msg(T.LINE, [...le(l.y, 2), ...le(l.spans.length, 2)]));
    for (const s of l.spans) {
      const px = f.format === FMT.RGB888 ? s.px.flat() : s.px.flatMap((p) => le(p, 2));
      out.push(...msg(T.SPAN, [...le(s.x, 2), ...le(s.px.length, 2), ...px]));
    }
  }
  out.push(...msg(T.FRAME_END, le(crc ?? crc32(frameShown(f)), 4)));
  return new Uint8Array(out);
}

// The panel (pw x ph RGB565) after frame f, by the crop/centre rule.
export function expectedPanel(f, pw, ph) {
  const shown = frameShown(f);
  const bpp = f.format === FMT.RGB888 ? 3 : 2;
  const out = new Uint16Array(pw * ph).fill(bg565(f.background));
  const axis = (fr, p) => (fr > p ? { src: Math.floor((fr - p) / 2), dst: 0, vis: p } : { src: 0, dst: Math.floor((p - fr) / 2), vis: fr });
  const ax = axis(f.width, pw), ay = axis(f.height, ph);
  for (let y = 0; y < ay.vis; y++) {
    for (let x = 0; x < ax.vis; x++) {
      const i = (y + ay.src) * f.width + (x + ax.src);
      const c = bpp === 2 ? shown[2 * i] | (shown[2 * i + 1] << 8) : to565(shown[3 * i], shown[3 * i + 1], shown[3 * i + 2]);
      out[(y + ay.dst) * pw + (x + ax.dst)] = c;
    }
  }
  return out;
}

// A deterministic pseudo-random generator (xorshift32) for test pixels.
export function rng(seed) {
  let s = seed >>> 0 || 1;
  return () => { s ^= s << 13; s >>>= 0; s ^= s >>> 17; s ^= s << 5; s >>>= 0; return s; };
}
