// goldens.mjs - the golden frames of tests/goldens.h, read from that header
// (the one place they are written): golden('teapot', 'affine') gives
// { scene, proj, checksum, cycles }. Throws when the header does not hold the
// expected table, so a changed layout fails the test instead of passing it.
import { readFileSync } from 'node:fs';

const text = readFileSync(new URL('../goldens.h', import.meta.url), 'utf8');
const table = text.slice(text.indexOf('pl_goldens[] = {'), text.indexOf('};', text.indexOf('pl_goldens[] = {')));
const entries = [...table.matchAll(/\{"(\w+)", RTL_PROJ_(AFFINE|EXACT), 0x([0-9a-f]{8})u, (\d+)u\}/g)].map((m) => ({
  scene: m[1],
  proj: m[2].toLowerCase(),
  checksum: parseInt(m[3], 16),
  cycles: Number(m[4]),
}));
if (entries.length === 0 || entries.length !== (table.match(/\{"/g) || []).length)
  throw new Error('tests/goldens.h: the pl_goldens table is not in the form goldens.mjs reads');

export function golden(scene, proj) {
  const g = entries.find((e) => e.scene === scene && e.proj === proj);
  if (!g) throw new Error(`tests/goldens.h: no golden for ${scene} ${proj}`);
  return g;
}
