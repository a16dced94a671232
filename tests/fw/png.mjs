// png.mjs - just enough PNG for the firmware tests and the docs picture:
// decode 8-bit RGB/RGBA non-interlaced images (all five row filters) and
// encode 8-bit RGB (filter 0). From the PNG specification (ISO/IEC 15948).
import { inflateSync, deflateSync } from 'node:zlib';
import { crc32 } from '../../firmware/emu/crc32.mjs';

const SIG = Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]);

export function decodePng(buf) {
  if (buf.length < 8 || !buf.subarray(0, 8).equals(SIG)) throw new Error('not a PNG');
  let o = 8, w = 0, h = 0, depth = 0, type = 0, interlace = 0;
  const idat = [];
  while (o + 8 <= buf.length) {
    const len = buf.readUInt32BE(o), kind = buf.toString('latin1', o + 4, o + 8);
    const data = buf.subarray(o + 8, o + 8 + len);
    if (kind === 'IHDR') { w = data.readUInt32BE(0); h = data.readUInt32BE(4); depth = data[8]; type = data[9]; interlace = data[12]; }
    else if (kind === 'IDAT') idat.push(data);
    else if (kind === 'IEND') break;
    o += 12 + len;
  }
  if (depth !== 8 || (type !== 2 && type !== 6) || interlace) throw new Error(`PNG type ${type} depth ${depth} interlace ${interlace}: not supported`);
  const ch = type === 2 ? 3 : 4, stride = w * ch;
  const raw = inflateSync(Buffer.concat(idat));
  const px = new Uint8Array(w * h * 3);
  let prev = new Uint8Array(stride), cur = new Uint8Array(stride);
  for (let y = 0; y < h; y++) {
    const f = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= ch ? cur[i - ch] : 0, b = prev[i], c = i >= ch ? prev[i - ch] : 0;
      let v = line[i];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      } else if (f !== 0) throw new Error(`PNG row filter ${f}`);
      cur[i] = v & 0xff;
    }
    for (let x = 0; x < w; x++) for (let k = 0; k < 3; k++) px[(y * w + x) * 3 + k] = cur[x * ch + k];
    [prev, cur] = [cur, prev];
  }
  return { width: w, height: h, rgb: px };
}

function chunk(kind, data) {
  const head = Buffer.alloc(8);
  head.writeUInt32BE(data.length, 0);
  head.write(kind, 4, 'latin1');
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(Buffer.concat([head.subarray(4), data])), 0);
  return Buffer.concat([head, data, crc]);
}

export function encodePng(width, height, rgb) {
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8; ihdr[9] = 2;
  const raw = Buffer.alloc(height * (width * 3 + 1));
  for (let y = 0; y < height; y++) Buffer.from(rgb.buffer, rgb.byteOffset + y * width * 3, width * 3).copy(raw, y * (width * 3 + 1) + 1);
  return Buffer.concat([SIG, chunk('IHDR', ihdr), chunk('IDAT', deflateSync(raw, { level: 9 })), chunk('IEND', Buffer.alloc(0))]);
}

// RGB565 panel (Uint16Array) to 8-bit RGB, each channel's bits replicated.
export function rgb565ToRgb(px) {
  const out = new Uint8Array(px.length * 3);
  for (let i = 0; i < px.length; i++) {
    const r = px[i] >> 11, g = (px[i] >> 5) & 63, b = px[i] & 31;
    out[3 * i] = (r << 3) | (r >> 2); out[3 * i + 1] = (g << 2) | (g >> 4); out[3 * i + 2] = (b << 3) | (b >> 2);
  }
  return out;
}

// A frame for plproto.encodeFrame from an RGB image: runs of pixels that are
// not the background colour become spans, as the line-out unit sends them.
export function frameFromRgb(img, { frame = 1, background = null } = {}) {
  const { width, height, rgb } = img;
  const bg = background ?? ((rgb[0] << 16) | (rgb[1] << 8) | rgb[2]);
  const lines = [];
  for (let y = 0; y < height; y++) {
    const spans = [];
    let x = 0;
    while (x < width) {
      const isBg = (i) => ((rgb[3 * i] << 16) | (rgb[3 * i + 1] << 8) | rgb[3 * i + 2]) === bg;
      if (isBg(y * width + x)) { x++; continue; }
      const x0 = x, px = [];
      while (x < width && !isBg(y * width + x) && px.length < 16384) { const i = 3 * (y * width + x); px.push([rgb[i], rgb[i + 1], rgb[i + 2]]); x++; }
      spans.push({ x: x0, px });
    }
    if (spans.length) lines.push({ y, spans });
  }
  return { frame, width, height, format: 1, background: bg, lines };
}
