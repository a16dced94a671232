// test_st7789.mjs - the runner's ST7789 model (firmware/emu/st7789.mjs) fed
// byte by byte, as the ST7789VW datasheet describes the interface: commands
// with DC low, parameters and pixels with DC high, CASET/RASET windows,
// RAMWR filling the window row by row, MADCTL's row/column exchange, and the
// counts of what a panel would ignore. Suite st7789_model (no image needed).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ST7789 } from '../../firmware/emu/st7789.mjs';

const cmd = (lcd, c, ...params) => { lcd.byte(c, false); for (const p of params) lcd.byte(p, true); };
const px = (lcd, ...colours) => { for (const c of colours) { lcd.byte(c >> 8, true); lcd.byte(c & 0xff, true); } };
const win = (lcd, x0, y0, x1, y1) => {
  cmd(lcd, 0x2a, x0 >> 8, x0 & 0xff, x1 >> 8, x1 & 0xff);
  cmd(lcd, 0x2b, y0 >> 8, y0 & 0xff, y1 >> 8, y1 & 0xff);
  cmd(lcd, 0x2c);
};
const init = (lcd, madctl = 0) => { cmd(lcd, 0x01); cmd(lcd, 0x11); cmd(lcd, 0x3a, 0x55); cmd(lcd, 0x36, madctl); };

test('RAMWR fills the CASET/RASET window row by row, high byte first', () => {
  const lcd = new ST7789({ width: 240, height: 240 });
  init(lcd);
  win(lcd, 10, 20, 11, 21);
  px(lcd, 0x1234, 0xabcd, 0x0f0f, 0xf00f);
  const p = lcd.panel();
  assert.equal(p[20 * 240 + 10], 0x1234);
  assert.equal(p[20 * 240 + 11], 0xabcd);
  assert.equal(p[21 * 240 + 10], 0x0f0f);
  assert.equal(p[21 * 240 + 11], 0xf00f);
  assert.equal(p[0], 0, 'the rest stays black');
  assert.deepEqual(lcd.counts(), { cmds: 7, ramwr_bytes: 8, windows: 1, errors: 0, inits: 1 });
  px(lcd, 0x7777); // past the window's end
  assert.equal(lcd.counts().errors, 1);
});

test('what a panel ignores is counted: data without a command, unknown commands, 18-bit RAMWR, bad windows, CS mid-pixel', () => {
  const lcd = new ST7789({ width: 240, height: 240 });
  lcd.byte(0x55, true); // data before any command
  assert.equal(lcd.counts().errors, 1);
  cmd(lcd, 0xee); // not a command the model knows
  assert.equal(lcd.counts().errors, 2);
  cmd(lcd, 0x2c); // RAMWR while COLMOD is still the reset 18-bit default
  assert.equal(lcd.counts().errors, 3);
  cmd(lcd, 0x3a, 0x55);
  cmd(lcd, 0x2a, 0, 10, 0, 5); // start > end
  assert.equal(lcd.counts().errors, 4);
  cmd(lcd, 0x2b, 0x01, 0x40, 0x01, 0x40); // row 320 of 320
  assert.equal(lcd.counts().errors, 5);
  win(lcd, 0, 0, 1, 1);
  lcd.byte(0x12, true);
  lcd.csHigh(); // half a pixel
  assert.equal(lcd.counts().errors, 6);
  lcd.byte(0x34, true); // RAMWR ended by CS
  assert.equal(lcd.counts().errors, 7);
});

test('MADCTL MV exchanges rows and columns: 320 columns, 240 rows', () => {
  const lcd = new ST7789({ width: 320, height: 240 });
  init(lcd, 0x60);
  win(lcd, 319, 239, 319, 239);
  px(lcd, 0xbeef);
  assert.equal(lcd.counts().errors, 0);
  assert.equal(lcd.panel()[239 * 320 + 319], 0xbeef);
  cmd(lcd, 0x36, 0x00); // portrait: column 319 is out of range
  cmd(lcd, 0x2a, 0x01, 0x3f, 0x01, 0x3f);
  assert.equal(lcd.counts().errors, 1);
});

test('the panel window sits at its offsets in controller memory (240x135 at 40, 53)', () => {
  const lcd = new ST7789({ width: 240, height: 135, xoff: 40, yoff: 53 });
  init(lcd, 0x60);
  win(lcd, 40, 53, 41, 53);
  px(lcd, 0x1111, 0x2222);
  win(lcd, 279, 187, 279, 187);
  px(lcd, 0x3333);
  win(lcd, 0, 0, 0, 0); // outside the glass: in memory, not on the panel
  px(lcd, 0x4444);
  const p = lcd.panel();
  assert.equal(p.length, 240 * 135);
  assert.deepEqual([p[0], p[1], p[134 * 240 + 239]], [0x1111, 0x2222, 0x3333]);
  assert.ok(!p.includes(0x4444));
});

test('SWRESET restores register defaults but keeps the frame memory', () => {
  const lcd = new ST7789({ width: 240, height: 240 });
  init(lcd);
  win(lcd, 0, 0, 0, 0);
  px(lcd, 0xaaaa);
  cmd(lcd, 0x01);
  assert.equal(lcd.colmod, 0x66);
  assert.equal(lcd.panel()[0], 0xaaaa);
  assert.equal(lcd.counts().inits, 2);
});
