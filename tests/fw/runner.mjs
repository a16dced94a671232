// runner.mjs - drives firmware/emu/serve.mjs over its line protocol for the tests.
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';

export class Runner {
  constructor(node, serve, image, extra = []) {
    this.proc = spawn(node, [serve, '--image', image, ...extra], { stdio: ['pipe', 'pipe', 'pipe'] });
    this.stderr = '';
    this.proc.stderr.on('data', (d) => { this.stderr += d; });
    this.waiters = [];
    this.lines = [];
    createInterface({ input: this.proc.stdout }).on('line', (l) => {
      const w = this.waiters.shift();
      if (w) w(l); else this.lines.push(l);
    });
    // 'close': the process ended and its stdout and stderr are drained
    this.exited = new Promise((res) => this.proc.on('close', (code) => res(code)));
  }

  next() {
    if (this.lines.length) return Promise.resolve(this.lines.shift());
    return new Promise((res) => this.waiters.push(res));
  }

  async req(line) {
    this.proc.stdin.write(line + '\n');
    return this.next();
  }

  async ok(line) {
    const r = await this.req(line);
    if (!r.startsWith('OK')) throw new Error(`${line.slice(0, 60)} -> ${r}\n${this.stderr}`);
    return r.slice(2).trim();
  }

  async close() {
    this.proc.stdin.end('QUIT\n');
    return this.exited;
  }
}
