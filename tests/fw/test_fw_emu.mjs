// test_fw_emu.mjs - the real RP2040 display-board image in rp2040js, driven
// through firmware/emu/serve.mjs as a USB host would: enumeration and
// descriptors, the protocol's control requests, hand-built span streams, the
// decoded ST7789 panel against the crop/centre rule, malformed streams, bus
// reset mid-frame. Run by meson (suite fw_emu); exits 77 (skip) when the
// image or rp2040js is not there.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, mkdtempSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { Runner } from './runner.mjs';
import { FMT, encodeFrame, expectedPanel, frameShown, msg, rng, bg565 } from './plproto.mjs';
import { crc32 } from '../../firmware/emu/crc32.mjs';
import { readBoardDesc } from '../../firmware/emu/board.mjs';
import { decodePng, frameFromRgb } from './png.mjs';
import { golden } from './goldens.mjs';
import { execFileSync } from 'node:child_process';

const { PL_FW_IMAGE: image, PL_EMU_SERVE: serve, PL_NODE: node } = process.env;
if (!image || !serve || !node) {
  console.log('SKIP: PL_FW_IMAGE/PL_EMU_SERVE/PL_NODE not set (no arm-none-eabi-gcc, or no firmware/emu/node_modules: run scripts/setup.sh)');
  process.exit(77);
}

// the panel the image was built for (fw_panel), from its board descriptor
const { width: PW, height: PH } = readBoardDesc(new Uint8Array(readFileSync(image)));
const tmp = mkdtempSync(join(tmpdir(), 'pl-fw-'));
const r = new Runner(node, serve, image);
const ready = await r.next();
after(async () => { await r.close(); rmSync(tmp, { recursive: true, force: true }); });

const h2 = (n) => n.toString(16).padStart(2, '0');
const setup = (bm, req, val, idx, len) =>
  [bm, req, val & 0xff, val >> 8, idx & 0xff, idx >> 8, len & 0xff, len >> 8].map(h2).join('');
const bytes = (hexs) => (hexs === '-' ? new Uint8Array(0) : new Uint8Array(Buffer.from(hexs, 'hex')));
const u32 = (b, o) => (b[o] | (b[o + 1] << 8) | (b[o + 2] << 16) | (b[o + 3] << 24)) >>> 0;
const u16 = (b, o) => b[o] | (b[o + 1] << 8);

async function status() {
  const b = bytes(await r.ok(`CTRL ${setup(0xc1, 2, 0, 0, 52)} -`));
  assert.equal(b.length, 52);
  return { frames: u32(b, 0), crc: u32(b, 4), errors: Array.from({ length: 10 }, (_, i) => u32(b, 8 + 4 * i)), last: u16(b, 48) };
}
async function counters() {
  const b = bytes(await r.ok(`CTRL ${setup(0xc1, 4, 0, 0, 16)} -`));
  assert.equal(b.length, 16);
  return { bytes: u32(b, 0), begun: u32(b, 4), resets: u32(b, 8), usbErrors: u32(b, 12) };
}
async function send(data) {
  for (let o = 0; o < data.length; o += 16384) {
    const part = data.subarray(o, o + 16384);
    assert.equal(await r.ok(`BULKOUT 1 ${Buffer.from(part).toString('hex')}`), String(part.length));
  }
}
async function panel() {
  const path = join(tmp, 'panel.raw');
  const [w, h, crc] = (await r.ok(`PANEL ${path}`)).split(' ');
  const raw = readFileSync(path);
  assert.equal(Number(w), PW);
  assert.equal(Number(h), PH);
  assert.equal(raw.length, PW * PH * 2);
  assert.equal(crc, crc32(raw).toString(16).padStart(8, '0'));
  return new Uint16Array(raw.buffer, raw.byteOffset, raw.length / 2);
}
function samePanel(got, want, what) {
  for (let i = 0; i < want.length; i++) {
    if (got[i] !== want[i]) {
      assert.fail(`${what}: panel pixel (${i % PW}, ${Math.floor(i / PW)}) is 0x${got[i].toString(16)}, expected 0x${want[i].toString(16)}`);
    }
  }
}
async function lcdErrors() {
  return Number(/errors=(\d+)/.exec(await r.ok('LCD'))[1]);
}

// A frame with random spans: every `step`-th row, spans at pseudo-random x.
function randomFrame(seed, width, height, format, { step = 1, frame = 1 } = {}) {
  const rnd = rng(seed);
  const lines = [];
  for (let y = 0; y < height; y += step) {
    const spans = [];
    let x = rnd() % 8;
    while (x < width) {
      const len = Math.min(width - x, 1 + (rnd() % 40));
      const px = Array.from({ length: len }, () => (format === FMT.RGB565 ? rnd() & 0xffff : [rnd() & 0xff, rnd() & 0xff, rnd() & 0xff]));
      spans.push({ x, px });
      x += len + (rnd() % 20);
    }
    lines.push({ y, spans });
  }
  return { frame, width, height, format, background: rnd() & 0xffffff, lines };
}

test('READY: the runner enumerated the board; descriptors as CONTRACT 2 says', () => {
  const f = ready.split(' ');
  assert.equal(f[0], 'READY', ready + r.stderr);
  const dev = bytes(f[1]), cfg = bytes(f[2]);
  assert.equal(dev.length, 18);
  assert.equal(u16(dev, 8), 0x1209);
  assert.equal(u16(dev, 10), 0x0001);
  assert.equal(dev[7], 64);
  assert.deepEqual([dev[14], dev[15], dev[16]], [1, 2, 3]); // string indices
  assert.equal(u16(cfg, 2), cfg.length);
  assert.equal(cfg[9 + 5], 0xff); // interface class: vendor
  assert.deepEqual(Array.from(cfg.subarray(18, 32)), [7, 5, 0x01, 2, 64, 0, 0, 7, 5, 0x81, 2, 64, 0, 0]);
});

test('string descriptors: language, manufacturer, product, emulation serial', async () => {
  const str = async (i) => {
    const b = bytes(await r.ok(`CTRL ${setup(0x80, 6, 0x0300 | i, 0x0409, 255)} -`));
    assert.equal(b[0], b.length);
    assert.equal(b[1], 3);
    return b;
  };
  assert.deepEqual(Array.from(await str(0)), [4, 3, 0x09, 0x04]);
  const text = (b) => Buffer.from(b.subarray(2)).toString('utf16le');
  assert.equal(text(await str(1)), 'patchline');
  assert.equal(text(await str(2)), 'patchline display board');
  assert.equal(text(await str(3)), 'EMU00000000');
  // a short read gets the first bytes only
  const part = bytes(await r.ok(`CTRL ${setup(0x80, 6, 0x0302, 0x0409, 6)} -`));
  assert.deepEqual(Array.from(part), [48, 3, 0x70, 0, 0x61, 0]);
});

test('GET_INFO, GET_STATUS and GET_COUNTERS before any frame; unknown requests stall', async () => {
  const info = bytes(await r.ok(`CTRL ${setup(0xc1, 1, 0, 0, 20)} -`));
  assert.equal(u32(info, 0), 0x31424c50);
  assert.equal(u16(info, 4), 1);
  assert.deepEqual([u16(info, 6), u16(info, 8)], [1024, 1024]);
  assert.equal(info[10], 3); // RGB565 and RGB888
  assert.equal(info[11], 1); // RLD565
  assert.equal(u32(info, 12), 16384);
  const s = await status();
  assert.equal(s.frames, 0);
  assert.deepEqual(s.errors, new Array(10).fill(0));
  const before = await counters();
  assert.equal(before.bytes, 0);
  assert.equal(before.resets, 1); // the runner's reset before enumerating
  assert.equal(await r.req(`CTRL ${setup(0xc1, 0x63, 0, 0, 8)} -`), 'STALL');
  assert.equal(await r.req(`CTRL ${setup(0x80, 6, 0x0309, 0x0409, 255)} -`), 'STALL'); // no string 9
  assert.equal(await r.req(`CTRL ${setup(0x41, 1, 0, 0, 0)} -`), 'STALL'); // GET_INFO the wrong way
  assert.equal((await counters()).usbErrors, before.usbErrors + 3);
  // standard requests still work after a stall
  assert.equal(await r.ok(`CTRL ${setup(0x80, 8, 0, 0, 1)} -`), '01'); // GET_CONFIGURATION
  assert.equal(await r.ok(`CTRL ${setup(0x80, 0, 0, 0, 2)} -`), '0000'); // GET_STATUS (device)
});

test('the panel is black before any frame', async () => {
  const p = await panel();
  assert.ok(p.every((v) => v === 0));
});

test('a small RGB565 frame is centred on its background', async () => {
  const f = randomFrame(7, 100, 60, FMT.RGB565, { step: 3 }); // smaller than every fw_panel
  const s0 = await status();
  await send(encodeFrame(f));
  const s = await status();
  assert.equal(s.frames, s0.frames + 1);
  assert.equal(s.crc, crc32(frameShown(f)));
  const p = await panel();
  samePanel(p, expectedPanel(f, PW, PH), '100x60 centred');
  // the rule itself, spelled out: offsets floor((P - F) / 2), e.g. 70 and 90 on 240x240
  assert.equal(p[0], bg565(f.background));
  const sp = f.lines[0].spans[0];
  assert.equal(p[Math.floor((PH - 60) / 2) * PW + Math.floor((PW - 100) / 2) + sp.x], sp.px[0]);
  assert.equal(await lcdErrors(), 0);
});

test('a large RGB888 frame shows its centre, truncated to RGB565', async () => {
  const f = randomFrame(11, 341, 250, FMT.RGB888, { step: 2, frame: 2 }); // larger than every fw_panel
  const s0 = await status();
  await send(encodeFrame(f));
  const s = await status();
  assert.equal(s.frames, s0.frames + 1, JSON.stringify(s));
  assert.equal(s.crc, crc32(frameShown(f)));
  samePanel(await panel(), expectedPanel(f, PW, PH), '341x250 cropped');
  assert.equal(await lcdErrors(), 0);
});

test('a frame of the panel size in 16 KiB transfers; status on bulk IN 0x81', async () => {
  const f = randomFrame(3, PW, PH, FMT.RGB565, { frame: 3 });
  const data = encodeFrame(f);
  const c0 = await counters();
  await send(data);
  const c = await counters();
  assert.equal(c.bytes - c0.bytes, data.length);
  assert.equal(c.begun - c0.begun, 1);
  samePanel(await panel(), expectedPanel(f, PW, PH), 'panel-sized');
  // the board posts its status after each frame on bulk IN 0x81
  const s = await status();
  let last = null;
  for (;;) {
    const rep = await r.req('BULKIN 1 64');
    if (rep === 'TIMEOUT') break;
    last = bytes(rep.slice(3));
  }
  assert.ok(last, 'a status packet on bulk IN');
  assert.equal(last.length, 52);
  assert.equal(u32(last, 0), s.frames);
  assert.equal(u32(last, 4), s.crc);
});

test('the largest frame the board takes (1024x1024, one span) fits the default budget', async () => {
  // its FRAME_END makes the core CRC a million background pixels: ~49 M cycles, ~370 ms at 133 MHz
  const f = { frame: 10, width: 1024, height: 1024, format: FMT.RGB565, background: 0x123456,
    lines: [{ y: 512, spans: [{ x: 500, px: [0xffff, 0xf800, 0x07e0] }] }] };
  const s0 = await status();
  await send(encodeFrame(f));
  const s = await status();
  assert.equal(s.frames, s0.frames + 1);
  assert.equal(s.crc, crc32(frameShown(f)));
  samePanel(await panel(), expectedPanel(f, PW, PH), '1024x1024 centre');
});

test('a malformed stream is counted; the next frame is shown correctly', async () => {
  const s0 = await status();
  const junk = new Uint8Array(37).fill(0xaa);
  const badType = new Uint8Array(msg(9, []));
  const endNoBegin = new Uint8Array(msg(4, [1, 2, 3, 4]));
  const f = randomFrame(5, 200, 230, FMT.RGB565, { step: 5, frame: 4 });
  const wrongCrc = encodeFrame(f, { crc: 0x12345678 });
  await send(new Uint8Array([...badType, ...endNoBegin, ...junk, ...wrongCrc]));
  const s1 = await status();
  assert.equal(s1.frames, s0.frames, 'a frame with a wrong CRC is not counted as shown');
  assert.ok(s1.errors[0] >= s0.errors[0] + 37, 'junk bytes skipped');
  assert.equal(s1.errors[1], s0.errors[1] + 1, 'one loss of sync');
  assert.equal(s1.errors[2], s0.errors[2] + 1, 'unknown type');
  assert.equal(s1.errors[6], s0.errors[6] + 1, 'FRAME_END without FRAME_BEGIN');
  assert.equal(s1.errors[9], s0.errors[9] + 1, 'CRC');
  const g = randomFrame(6, PW - 1, PH + 1, FMT.RGB565, { step: 1, frame: 5 }); // odd margins both ways
  await send(encodeFrame(g));
  const s2 = await status();
  assert.equal(s2.frames, s1.frames + 1);
  assert.equal(s2.crc, crc32(frameShown(g)));
  samePanel(await panel(), expectedPanel(g, PW, PH), 'after a malformed stream');
});

test('a bus reset mid-frame: re-enumerated, partial frame dropped, next frame correct', async () => {
  const f = randomFrame(8, 240, 240, FMT.RGB565, { frame: 6 });
  const data = encodeFrame(f);
  const s0 = await status();
  const c0 = await counters();
  // stop inside a SPAN's pixels, half-way through the frame
  await send(data.subarray(0, Math.floor(data.length / 2) + 3));
  assert.equal(await r.ok('RESET'), '');
  const c1 = await counters();
  assert.equal(c1.resets, c0.resets + 1);
  const p = await panel();
  const want = expectedPanel(f, PW, PH);
  samePanel(p.subarray(0, PW * 40), want.subarray(0, PW * 40), 'the first rows of the cut frame');
  const g = randomFrame(9, 240, 240, FMT.RGB565, { step: 2, frame: 7 });
  await send(encodeFrame(g));
  const s = await status();
  assert.equal(s.frames, s0.frames + 1);
  assert.equal(s.crc, crc32(frameShown(g)));
  samePanel(await panel(), expectedPanel(g, PW, PH), 'after a bus reset');
  assert.equal(await lcdErrors(), 0);
});

test('the golden rtl teapot (256x256) shows bit for bit, cropped to the panel', async (t) => {
  if (!process.env.PL_CLI) return t.skip('PL_CLI not set');
  const png = join(tmp, 'teapot.png');
  // the view and light of the golden frames (tests/goldens.h)
  execFileSync(process.env.PL_CLI, ['render', 'teapot', '--size', '256x256', '--light', '-0.5,-1,1', '--projection', 'affine', '-o', png], { stdio: 'ignore' });
  const img = decodePng(readFileSync(png));
  let fnv = 0x811c9dc5;
  for (const b of img.rgb) fnv = Math.imul(fnv ^ b, 16777619) >>> 0;
  assert.equal(fnv, golden('teapot', 'affine').checksum, 'the PNG is the golden framebuffer (tests/goldens.h)');
  const f = frameFromRgb(img, { frame: 8 });
  const s0 = await status();
  await send(encodeFrame(f));
  const s = await status();
  assert.equal(s.frames, s0.frames + 1);
  assert.equal(s.crc, crc32(img.rgb), 'the board CRC of the frame is the CRC of the framebuffer');
  const p = await panel();
  const ax = (fr, pn) => (fr > pn ? [Math.floor((fr - pn) / 2), 0, pn] : [0, Math.floor((pn - fr) / 2), fr]);
  const [sx, dx, vw] = ax(256, PW), [sy, dy, vh] = ax(256, PH);
  const want = new Uint16Array(PW * PH); // black background everywhere else
  for (let y = 0; y < vh; y++) {
    for (let x = 0; x < vw; x++) {
      const i = 3 * ((y + sy) * 256 + x + sx);
      want[(y + dy) * PW + x + dx] = ((img.rgb[i] >> 3) << 11) | ((img.rgb[i + 1] >> 2) << 5) | (img.rgb[i + 2] >> 3);
    }
  }
  samePanel(p, want, 'golden teapot');
  assert.equal(await lcdErrors(), 0);
});

async function ramwrBytes() {
  return Number(/ramwr_bytes=(\d+)/.exec(await r.ok('LCD'))[1]);
}

// Damage-only redraw (docs/firmware.md): frames on one background repaint only
// their spans and what the last frame drew that they do not cover. Whatever
// the board skips, the panel after each frame must be the full repaint.
test('damage-only redraw: frames on one background, each panel equals its full repaint', async () => {
  const bg = 0x203040;
  const frames = [
    randomFrame(21, PW, PH, FMT.RGB565, { step: 1, frame: 21 }),          // dense
    randomFrame(22, PW, PH, FMT.RGB565, { step: 7, frame: 22 }),          // sparse: most rows cleared
    randomFrame(23, 100, 60, FMT.RGB888, { step: 2, frame: 23 }),         // smaller: centred
    randomFrame(24, PW + 101, PH + 31, FMT.RGB565, { step: 3, frame: 24 }), // larger: cropped
    { frame: 25, width: PW, height: PH, format: FMT.RGB565, background: bg, lines: [] }, // empty
    randomFrame(26, PW, PH, FMT.RGB565, { step: 2, frame: 26 }),
  ];
  let full = 0;
  for (const f of frames) {
    f.background = bg;
    const w0 = await ramwrBytes();
    const s0 = await status();
    await send(encodeFrame(f));
    const s = await status();
    assert.equal(s.frames, s0.frames + 1, `frame ${f.frame}`);
    assert.equal(s.crc, crc32(frameShown(f)), `frame ${f.frame}: the CRC of the frame as shown`);
    samePanel(await panel(), expectedPanel(f, PW, PH), `frame ${f.frame}`);
    const wrote = (await ramwrBytes()) - w0;
    if (wrote >= PW * PH * 2) full++;
    if (f.frame === 25) assert.ok(wrote < PW * PH * 2, `the empty frame cleared only the last frame's extents (${wrote} B)`);
  }
  assert.ok(full <= 2, `${full} of 6 frames wrote a whole panel or more: the first may (new background), the dense one may`);
  assert.equal(await lcdErrors(), 0);
});

test('damage-only redraw: after a frame cut off, the next frame on the same background is painted whole', async () => {
  const bg = 0x405060;
  const a = randomFrame(31, PW, PH, FMT.RGB565, { step: 1, frame: 31 });
  a.background = bg;
  await send(encodeFrame(a));
  const cut = randomFrame(32, PW, PH, FMT.RGB565, { step: 1, frame: 32 });
  cut.background = bg;
  const data = encodeFrame(cut);
  await send(data.subarray(0, Math.floor(data.length / 3)));
  assert.equal(await r.ok('RESET'), '');
  const g = randomFrame(33, PW, PH, FMT.RGB565, { step: 9, frame: 33 });
  g.background = bg;
  const w0 = await ramwrBytes();
  await send(encodeFrame(g));
  assert.ok((await ramwrBytes()) - w0 >= PW * PH * 2, 'a full repaint');
  samePanel(await panel(), expectedPanel(g, PW, PH), 'after a cut frame');
  // a frame dropped by the core: half its lines and no FRAME_END, then the next
  // FRAME_BEGIN; and a whole frame with a wrong CRC
  const h = randomFrame(34, PW, PH, FMT.RGB565, { step: 1, frame: 34 });
  h.background = bg;
  h.lines = h.lines.slice(0, h.lines.length >> 1);
  const hd = encodeFrame(h);
  const bad = randomFrame(36, PW, PH, FMT.RGB565, { step: 1, frame: 36 });
  bad.background = bg;
  await send(new Uint8Array([...hd.subarray(0, hd.length - 12), ...encodeFrame(bad, { crc: 0x1234 })]));
  const k = randomFrame(35, PW, PH, FMT.RGB565, { step: 11, frame: 35 });
  k.background = bg;
  const s0 = await status();
  const w1 = await ramwrBytes();
  await send(encodeFrame(k));
  assert.equal((await status()).frames, s0.frames + 1);
  assert.ok((await ramwrBytes()) - w1 >= PW * PH * 2, 'a full repaint after a frame with a wrong CRC');
  samePanel(await panel(), expectedPanel(k, PW, PH), 'after dropped frames');
  assert.equal(await lcdErrors(), 0);
});

test('damage-only redraw across an orbiting teapot: every frame equals its full repaint', async (t) => {
  if (!process.env.PL_CLI) return t.skip('PL_CLI not set');
  const png = join(tmp, 'orbit.png');
  const N = 8;
  let sumWrote = 0;
  for (let k = 0; k < N; k++) {
    // frame k of `patchline stream --orbit 15` (the virtual board keeps the last frame)
    execFileSync(process.env.PL_CLI, ['stream', 'teapot', '--device', `virtual:${png}`, '--size', `${PW}x${PH}`,
      '--format', 'rgb888', '--frames', String(k + 1), '--orbit', '15', '-q'], { stdio: 'ignore' });
    const f = frameFromRgb(decodePng(readFileSync(png)), { frame: 100 + k, background: 0 });
    if (k % 2) { // every other frame as RGB565
      for (const l of f.lines) for (const sp of l.spans) sp.px = sp.px.map(([rr, gg, bb]) => (((rr >> 3) << 11) | ((gg >> 2) << 5) | (bb >> 3)));
      f.format = FMT.RGB565;
    }
    const w0 = await ramwrBytes();
    const s0 = await status();
    await send(encodeFrame(f));
    const s = await status();
    assert.equal(s.frames, s0.frames + 1, `orbit frame ${k}`);
    assert.equal(s.crc, crc32(frameShown(f)), `orbit frame ${k}: CRC`);
    samePanel(await panel(), expectedPanel(f, PW, PH), `orbit frame ${k}`);
    if (k > 0) sumWrote += (await ramwrBytes()) - w0;
  }
  // the teapot covers about a fifth of a 240x240 panel: damage-only redraw writes far less than repaints
  assert.ok(sumWrote < (N - 1) * PW * PH * 2 * 0.6, `RAMWR bytes of frames 1..${N - 1}: ${sumWrote}`);
  assert.equal(await lcdErrors(), 0);
});

test('ENDPOINT_HALT on bulk OUT: halted endpoint takes nothing; CLEAR_FEATURE restores it', async () => {
  const epStatus = async () => (await r.ok(`CTRL ${setup(0x82, 0, 0, 0x01, 2)} -`));
  assert.equal(await epStatus(), '0000');
  assert.equal(await r.ok(`CTRL ${setup(0x02, 3, 0, 0x01, 0)} -`), '-'); // SET_FEATURE(ENDPOINT_HALT)
  assert.equal(await epStatus(), '0100');
  const f = randomFrame(12, 64, 48, FMT.RGB565, { frame: 9 });
  const data = Buffer.from(encodeFrame(f)).toString('hex');
  assert.equal(await r.req(`BULKOUT 1 ${data}`), 'TIMEOUT');
  assert.equal(await r.ok(`CTRL ${setup(0x02, 1, 0, 0x01, 0)} -`), '-'); // CLEAR_FEATURE(ENDPOINT_HALT)
  assert.equal(await epStatus(), '0000');
  assert.equal(await r.req(`CTRL ${setup(0x02, 3, 0, 0x05, 0)} -`), 'STALL'); // no endpoint 5
  const s0 = await status();
  assert.equal(await r.ok(`BULKOUT 1 ${data}`), String(data.length / 2));
  const s = await status();
  assert.equal(s.frames, s0.frames + 1);
  samePanel(await panel(), expectedPanel(f, PW, PH), 'after CLEAR_FEATURE');
});

test('the RESET request clears status and counters', async () => {
  assert.equal(await r.ok(`CTRL ${setup(0x41, 3, 0, 0, 0)} -`), '-');
  const s = await status();
  assert.equal(s.frames, 0);
  assert.deepEqual(s.errors, new Array(10).fill(0));
  const c = await counters();
  assert.deepEqual([c.bytes, c.begun, c.resets, c.usbErrors], [0, 0, 0, 0]);
  const m = /cmds=(\d+) ramwr_bytes=(\d+) windows=(\d+) errors=(\d+) inits=(\d+)/.exec(await r.ok('LCD'));
  assert.ok(m);
  assert.equal(Number(m[5]), 1, 'one init sequence');
  assert.ok(Number(m[2]) > PW * PH * 2 * 6, 'the frames went through RAMWR');
  assert.ok(Number(await r.ok('CYCLES')) > 0);
});

test('malformed requests get ERROR and the runner carries on', async () => {
  for (const bad of ['FROB', 'CTRL', 'CTRL 0102', 'CTRL zz00000000000000 -', 'CTRL 8006000100001200 abc',
    'BULKOUT 0 00', 'BULKOUT 1 0', 'BULKOUT x 00', 'BULKIN 1', 'BULKIN 1 -4', 'PANEL', `PANEL ${join(tmp, 'no', 'such', 'dir')}`, '']) {
    assert.match(await r.req(bad), /^ERROR /, bad);
  }
  assert.equal(await r.ok(`CTRL ${setup(0x80, 8, 0, 0, 1)} -`), '01');
});

test('the image also boots as the RP2040 bootrom enters a RAM UF2: at its first byte, as code', async () => {
  const x = new Runner(node, serve, image, ['--boot', 'bootrom']);
  const line = await x.next();
  assert.equal(line, ready, 'the same enumeration as through the vector table');
  const f = randomFrame(13, 50, 40, FMT.RGB565, { frame: 1 });
  assert.equal(await x.ok(`BULKOUT 1 ${Buffer.from(encodeFrame(f)).toString('hex')}`), String(encodeFrame(f).length));
  const b = bytes(await x.ok(`CTRL ${setup(0xc1, 2, 0, 0, 52)} -`));
  assert.equal(u32(b, 0), 1);
  assert.equal(u32(b, 4), crc32(frameShown(f)));
  await x.close();
});

test('the flash image boots from flash: boot2 checked and run, then in place (XIP)', async (t) => {
  const flash = process.env.PL_FW_FLASH_IMAGE;
  if (!flash) return t.skip('PL_FW_FLASH_IMAGE not set');
  const x = new Runner(node, serve, flash, ['--boot', 'flash']);
  const line = await x.next();
  assert.equal(line, ready, 'the same enumeration as the SRAM image');
  const f = randomFrame(14, PW, PH, FMT.RGB565, { step: 3, frame: 1 });
  const data = encodeFrame(f);
  for (let o = 0; o < data.length; o += 16384) {
    const part = data.subarray(o, o + 16384);
    assert.equal(await x.ok(`BULKOUT 1 ${Buffer.from(part).toString('hex')}`), String(part.length));
  }
  const b = bytes(await x.ok(`CTRL ${setup(0xc1, 2, 0, 0, 52)} -`));
  assert.equal(u32(b, 0), 1);
  assert.equal(u32(b, 4), crc32(frameShown(f)));
  const path = join(tmp, 'flash-panel.raw');
  await x.ok(`PANEL ${path}`);
  const raw = readFileSync(path);
  samePanel(new Uint16Array(raw.buffer, raw.byteOffset, raw.length / 2), expectedPanel(f, PW, PH), 'flash image');
  await x.close();
  // the image's reset handler is in flash: it starts in place
  const img = new Uint8Array(readFileSync(flash));
  assert.equal(u32(img, 0x104) >>> 28, 1, 'the reset handler is in flash (XIP)');
  // a boot2 whose checksum does not hold is refused, as the bootrom refuses it
  const bad = join(tmp, 'bad-flash.bin');
  const c = img.slice();
  c[17] ^= 0x40;
  writeFileSync(bad, c);
  const y = new Runner(node, serve, bad, ['--boot', 'flash']);
  assert.match(await y.next(), /^FAIL .*boot2 checksum/);
  assert.equal(await y.exited, 1);
  // the SRAM image is no flash image
  const z = new Runner(node, serve, image, ['--boot', 'flash']);
  assert.match(await z.next(), /^FAIL /);
  assert.equal(await z.exited, 1);
});

// The runner's SPI timing (docs/firmware.md, "SPI timing") and USB pacing.
const spiState = async (x) => {
  const m = /^hz=(\d+) frames=(\d+) busy_ns=(\d+) overlap_ns=(\d+) wait_ns=(\d+)$/.exec(await x.ok('SPI'));
  assert.ok(m, 'SPI reply');
  return { hz: Number(m[1]), frames: Number(m[2]), busy: Number(m[3]), overlap: Number(m[4]), wait: Number(m[5]) };
};
test('timed SPI: every frame takes its wire time at the firmware\'s 62.5 MHz; --spi instant takes none', async () => {
  const f = randomFrame(41, PW, PH, FMT.RGB565, { step: 1, frame: 41 });
  f.background = 0x314159; // a new background: the whole panel is painted too
  const data = encodeFrame(f);
  const a = await spiState(r), t0 = Number(await r.ok('TIME'));
  await send(data);
  await panel(); // lets the drawing queue reach the panel
  const b = await spiState(r), t1 = Number(await r.ok('TIME'));
  assert.equal(b.hz, 62500000, 'clk_peri 125 MHz / 2');
  const frames = b.frames - a.frames, busy = b.busy - a.busy;
  // the fill of the whole panel, then the spans' pixels, as 16-bit frames
  const px = PW * PH + f.lines.reduce((n, l) => n + l.spans.reduce((m, sp) => m + sp.px.length, 0), 0);
  assert.ok(frames >= px, `${frames} SPI frames for ${px} pixels`);
  // 8-bit frames take 9 SCK (144 ns), 16-bit ones 17 (272 ns): mode 0 has a gap of one SCK
  assert.ok(busy >= frames * 144 && busy <= frames * 272 + 1, `wire ${busy} ns for ${frames} frames`);
  assert.ok(busy >= px * 272, 'the pixels as 16-bit frames');
  assert.ok(t1 - t0 >= busy, 'the frame took at least its wire time');
  assert.ok(b.overlap - a.overlap <= busy, `overlap ${b.overlap - a.overlap} ns is a part of the wire time ${busy} ns`);
  assert.ok(b.wait - a.wait < busy, 'the CPU polls for the SPI only a part of it');
  samePanel(await panel(), expectedPanel(f, PW, PH), 'timed SPI');

  const x = new Runner(node, serve, image, ['--spi', 'instant']);
  assert.equal(await x.next(), ready);
  for (let o = 0; o < data.length; o += 16384) {
    const part = data.subarray(o, o + 16384);
    assert.equal(await x.ok(`BULKOUT 1 ${Buffer.from(part).toString('hex')}`), String(part.length));
  }
  const path = join(tmp, 'instant-panel.raw');
  await x.ok(`PANEL ${path}`);
  const raw = readFileSync(path);
  samePanel(new Uint16Array(raw.buffer, raw.byteOffset, raw.length / 2), expectedPanel(f, PW, PH), 'instant SPI');
  const c = await spiState(x);
  assert.deepEqual([c.hz, c.frames, c.busy], [0, 0, 0], 'rp2040js completes instant frames without timing them');
  await x.close();
});

test('--usb-bps paces bulk OUT: 16 KiB at 1.0 MB/s take at least 16 ms of emulated time', async () => {
  const x = new Runner(node, serve, image, ['--usb-bps', '1000000']);
  assert.equal(await x.next(), ready);
  const f = randomFrame(42, PW, PH, FMT.RGB565, { step: 1, frame: 1 });
  const part = encodeFrame(f).subarray(0, 16384);
  const t0 = Number(await x.ok('TIME'));
  assert.equal(await x.ok(`BULKOUT 1 ${Buffer.from(part).toString('hex')}`), '16384');
  const t1 = Number(await x.ok('TIME'));
  assert.ok(t1 - t0 >= 16384e3 - 64e3, `${t1 - t0} ns`); // the first packet goes at once
  assert.ok(t1 - t0 < 40e6, `${t1 - t0} ns: paced, not stalled`);
  await x.close();
});

test('the runner exits on EOF of stdin', async () => {
  const x = new Runner(node, serve, image);
  assert.match(await x.next(), /^READY /);
  x.proc.stdin.end();
  assert.equal(await x.exited, 0);
});

test('serve.mjs refuses bad arguments, naming the option', async () => {
  for (const [extra, want] of [[['--budget-ms', '0'], /--budget-ms/], [['--budget-ms', 'x'], /--budget-ms/],
    [['--boot', 'rom'], /--boot/], [['--spi', 'slow'], /--spi/], [['--usb-bps', '2000000'], /--usb-bps/],
    [['--frobnicate'], /--frobnicate/]]) {
    const x = new Runner(node, serve, image, extra);
    assert.equal(await x.exited, 2, extra.join(' '));
    assert.match(x.stderr, want);
  }
});

test('serve.mjs refuses a missing or foreign image clearly', async () => {
  const bad = join(tmp, 'not-an-image.bin');
  writeFileSync(bad, new Uint8Array(512).fill(7));
  for (const [path, want] of [[join(tmp, 'missing.bin'), /missing\.bin/], [bad, /PLBD/]]) {
    const x = new Runner(node, serve, path);
    const line = await x.next();
    assert.match(line, /^FAIL /);
    assert.match(line, want);
    assert.equal(await x.exited, 1);
  }
});
