#!/usr/bin/env node
// fw_panel_picture.mjs - the docs picture of the board: renders a scene with
// patchline (engine rtl), streams it through each firmware image running in
// rp2040js, and puts the decoded ST7789 panels side by side (grey frame
// around each panel) in one PNG.
//   node scripts/fw_panel_picture.mjs --cli build/patchline --out docs/firmware_panels.png \
//        [--size 320x240] [--scene teapot] IMAGE.bin...
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { Board } from '../firmware/emu/board.mjs';
import { UsbHost } from '../firmware/emu/usbhost.mjs';
import { encodeFrame } from '../tests/fw/plproto.mjs';
import { decodePng, encodePng, frameFromRgb, rgb565ToRgb } from '../tests/fw/png.mjs';

const args = process.argv.slice(2);
let cli = 'build/patchline', out = null, size = '320x240', scene = 'teapot';
const images = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--cli') cli = args[++i];
  else if (args[i] === '--out') out = args[++i];
  else if (args[i] === '--size') size = args[++i];
  else if (args[i] === '--scene') scene = args[++i];
  else images.push(args[i]);
}
if (!out || !images.length) {
  console.error('usage: fw_panel_picture.mjs --cli PATCHLINE --out OUT.png [--size WxH] [--scene S] IMAGE.bin...');
  process.exit(2);
}
const tmp = mkdtempSync(join(tmpdir(), 'pl-pic-'));
const png = join(tmp, 'frame.png');
execFileSync(cli, ['render', scene, '--size', size, '-o', png], { stdio: 'ignore' });
const frame = encodeFrame(frameFromRgb(decodePng(readFileSync(png))));
rmSync(tmp, { recursive: true, force: true });

const panels = images.map((path) => {
  const board = new Board(new Uint8Array(readFileSync(path)));
  const host = new UsbHost(board, { budgetNs: 2e9 });
  if (!host.waitEnabled(3e9) || !host.busReset()) throw new Error(`${path}: the board did not come up`);
  host.enumerate();
  for (let o = 0; o < frame.length; o += 16384) if (host.bulkOut(1, frame.subarray(o, o + 16384)) < 0) throw new Error(`${path}: bulk OUT timed out`);
  console.error(`${path}: panel ${board.desc.width}x${board.desc.height}, LCD ${JSON.stringify(board.lcd.counts())}`);
  return { w: board.desc.width, h: board.desc.height, rgb: rgb565ToRgb(board.lcd.panel()) };
});

const gap = 16, border = 2;
const W = panels.reduce((a, p) => a + p.w + 2 * border + gap, gap);
const H = Math.max(...panels.map((p) => p.h)) + 2 * (border + gap);
const img = new Uint8Array(W * H * 3).fill(255);
let x0 = gap;
for (const p of panels) {
  const y0 = gap + Math.floor((H - 2 * gap - p.h - 2 * border) / 2);
  for (let y = 0; y < p.h + 2 * border; y++) {
    for (let x = 0; x < p.w + 2 * border; x++) {
      const inside = x >= border && y >= border && x < p.w + border && y < p.h + border;
      const o = 3 * ((y0 + y) * W + x0 + x);
      if (inside) img.set(p.rgb.subarray(3 * ((y - border) * p.w + x - border), 3 * ((y - border) * p.w + x - border) + 3), o);
      else img.set([128, 128, 128], o);
    }
  }
  x0 += p.w + 2 * border + gap;
}
writeFileSync(out, encodePng(W, H, img));
console.error(`wrote ${out} (${W}x${H})`);
