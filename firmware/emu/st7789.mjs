// st7789.mjs - an ST7789 as the panel sees the SPI bus: every byte with the
// DC level at that moment (DC low: command, high: parameter or pixel data),
// CS high ends a RAMWR. Models the 240x320 frame memory in MADCTL's (column,
// row) space, CASET/RASET windows, RAMWR in RGB565 (COLMOD 0x55, high byte
// first) and the counters the runner reports. The panel shows a width x
// height window of that memory at (xoff, yoff) (the board descriptor).

export const CMD = {
  SWRESET: 0x01, SLPIN: 0x10, SLPOUT: 0x11, NORON: 0x13, INVOFF: 0x20, INVON: 0x21,
  DISPOFF: 0x28, DISPON: 0x29, CASET: 0x2a, RASET: 0x2b, RAMWR: 0x2c, MADCTL: 0x36,
  COLMOD: 0x3a, RAMWRC: 0x3c,
};
const NPARAM = { 0x2a: 4, 0x2b: 4, 0x36: 1, 0x3a: 1 };
const KNOWN = new Set(Object.values(CMD));

export class ST7789 {
  constructor({ width, height, xoff = 0, yoff = 0 }) {
    this.width = width;
    this.height = height;
    this.xoff = xoff;
    this.yoff = yoff;
    this.gram = new Uint16Array(320 * 320); // [row * 320 + col]; before any frame: black
    this.cmds = 0;
    this.ramwrBytes = 0;
    this.windows = 0;
    this.errors = 0;
    this.inits = 0;
    this.reset();
  }

  // Register state after SWRESET (or power-on); the frame memory keeps its content.
  reset() {
    this.madctl = 0;
    this.colmod = 0x66; // 18-bit after reset: RGB565 data needs COLMOD 0x55
    this.sleep = true;
    this.displayOn = false;
    this.inverted = false;
    this.xs = 0; this.xe = 239; this.ys = 0; this.ye = 319;
    this.cmd = -1; // command whose parameters are arriving
    this.params = [];
    this.writing = false;
    this.hi = -1;
  }

  // Column and row count of the memory in the current orientation (MV swaps).
  get cols() { return this.madctl & 0x20 ? 320 : 240; }
  get rows() { return this.madctl & 0x20 ? 240 : 320; }

  csHigh() {
    if (this.hi >= 0) this.errors++; // half a pixel
    this.writing = false;
    this.cmd = -1;
    this.hi = -1;
  }

  byte(value, dc) {
    value &= 0xff;
    if (!dc) return this.command(value);
    if (this.writing) return this.pixelByte(value);
    if (this.cmd < 0 || !(this.cmd in NPARAM)) { this.errors++; return; }
    this.params.push(value);
    if (this.params.length === NPARAM[this.cmd]) this.applyParams();
    else if (this.params.length > NPARAM[this.cmd]) this.errors++;
  }

  command(c) {
    this.cmds++;
    if (this.hi >= 0) this.errors++;
    this.hi = -1;
    this.writing = false;
    this.cmd = c;
    this.params = [];
    if (!KNOWN.has(c)) { this.errors++; this.cmd = -1; return; }
    switch (c) {
      case CMD.SWRESET: this.inits++; this.reset(); break;
      case CMD.SLPIN: this.sleep = true; break;
      case CMD.SLPOUT: this.sleep = false; break;
      case CMD.INVON: this.inverted = true; break;
      case CMD.INVOFF: this.inverted = false; break;
      case CMD.DISPON: this.displayOn = true; break;
      case CMD.DISPOFF: this.displayOn = false; break;
      case CMD.RAMWR:
        if ((this.colmod & 0x7) !== 5) this.errors++; // not 16 bits a pixel
        this.writing = true;
        this.px = this.xs; this.py = this.ys;
        break;
      case CMD.RAMWRC: this.writing = true; break;
      default: break;
    }
  }

  applyParams() {
    const p = this.params;
    const a = (p[0] << 8) | p[1], b = (p[2] << 8) | p[3];
    switch (this.cmd) {
      case CMD.CASET:
        if (a > b || b >= this.cols) this.errors++;
        this.xs = a; this.xe = b; this.windows++;
        break;
      case CMD.RASET:
        if (a > b || b >= this.rows) this.errors++;
        this.ys = a; this.ye = b;
        break;
      case CMD.MADCTL: this.madctl = p[0]; break;
      case CMD.COLMOD: this.colmod = p[0]; break;
      default: break;
    }
  }

  pixelByte(v) {
    this.ramwrBytes++;
    if (this.hi < 0) { this.hi = v; return; }
    const c = (this.hi << 8) | v;
    this.hi = -1;
    if (this.py > this.ye || this.px >= this.cols || this.py >= this.rows) {
      this.errors++; // past the window's end (the controller drops it)
    } else {
      this.gram[this.py * 320 + this.px] = c;
    }
    if (this.px >= this.xe) { this.px = this.xs; this.py++; } else this.px++;
  }

  // The picture the panel shows: width x height RGB565 values, row-major.
  panel() {
    const out = new Uint16Array(this.width * this.height);
    for (let y = 0; y < this.height; y++) {
      for (let x = 0; x < this.width; x++) {
        out[y * this.width + x] = this.gram[(y + this.yoff) * 320 + (x + this.xoff)];
      }
    }
    return out;
  }

  counts() {
    return { cmds: this.cmds, ramwr_bytes: this.ramwrBytes, windows: this.windows, errors: this.errors, inits: this.inits };
  }
}
