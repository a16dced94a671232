#!/usr/bin/env python3
"""synth.py - `ninja -C build synth-su`: the SU on the iCE40 HX8K.

For each su.adders setting at the default formats (xy 15.8, z 24, w 3.20):
  datapath  su_synth_dp: the TEST lanes and SPLIT lanes su.sv instantiates for
            that setting (hdl/synth_top.sv), LFSR-fed, outputs XOR-folded:
            yosys synth_ice40, then nextpnr-ice40 --hx8k (fmax, placed cells);
  su        su_synth_full: the whole SU (stack of su.stack_depth pieces,
            registers, control): yosys synth_ice40 only when it cannot fit
            (more logic cells than the part has), else placed as well;
  exact-datapath  su_synth_xdp: su.projection = exact's datapath (fmt.h_bits
            24): the TEST decision block with its multiplier stage (the
            HX8K has no DSP blocks: every product is LUTs and carry chains),
            the SPLIT lanes for that su.adders, one x/y and one zs divider;
  mul, div  su_synth_mul / su_synth_div: one multiplier of the exact TEST's
            stage (24 x 25 bits) and one PROJECT divider, registered, placed
            (adders is 0 in their rows).
--only exact-datapath (or any comma list of designs) runs just those and
merges the rows into an existing synth-su.json.
Writes OUT/synth-su.json: a list of {design, adders, test_lanes, split_lanes,
lut, ff, carry, bram, lc_estimate, fits, fmax_mhz, note}. fmax_mhz is null when
not placed. Slow (minutes per configuration); not a test.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

HX8K_LC = 7680
HX8K_BRAM = 32


def lanes(adders):
    ct0 = (519 + adders - 1) // adders
    cs = (144 + adders - 1) // adders
    tp = (48 + ct0 - 2) // (ct0 - 1)
    sl = (24 + cs - 1) // cs
    return tp, sl


def yosys_stat(yosys, srcs, top, params, outdir, tag):
    js = os.path.join(outdir, tag + '.json')
    log = os.path.join(outdir, tag + '.yosys.log')
    chp = ' '.join('-chparam %s %d' % kv for kv in params.items())
    script = ('read_verilog -sv %s; hierarchy -top %s %s; synth_ice40 -top %s -json %s; stat'
              % (' '.join(srcs), top, chp, top, js))
    t0 = time.monotonic()
    r = subprocess.run([yosys, '-l', log, '-q', '-p', script], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        raise RuntimeError('yosys failed for %s (see %s)' % (tag, log))
    text = open(log).read()
    # the last "Number of cells" block is the top's flattened design
    block = text[text.rfind('Printing statistics'):]
    cells = {}
    for m in re.finditer(r'^\s+(SB_\w+)\s+(\d+)\s*$', block, re.M):
        cells[m.group(1)] = cells.get(m.group(1), 0) + int(m.group(2))
    lut = cells.get('SB_LUT4', 0)
    ff = sum(v for k, v in cells.items() if k.startswith('SB_DFF'))
    carry = cells.get('SB_CARRY', 0)
    bram = sum(v for k, v in cells.items() if k.startswith('SB_RAM40'))
    return js, {'lut': lut, 'ff': ff, 'carry': carry, 'bram': bram, 'yosys_s': round(dt, 1)}


def place(nextpnr, js, outdir, tag):
    rep = os.path.join(outdir, tag + '.report.json')
    log = os.path.join(outdir, tag + '.nextpnr.log')
    t0 = time.monotonic()
    r = subprocess.run([nextpnr, '--hx8k', '--package', 'ct256', '--json', js, '--pcf-allow-unconstrained',
                        '--freq', '100', '--timing-allow-fail', '--report', rep, '--log', log, '-q'],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        text = open(log).read() if os.path.exists(log) else r.stdout
        m = re.search(r'of (\d+) ICESTORM_LCs', text)
        if m:
            return None, round(dt, 1), ['does not fit the HX8K: the packed design needs %s of its %d logic cells'
                                        % (m.group(1), HX8K_LC)]
        return None, round(dt, 1), r.stdout.strip().splitlines()[-1:] if r.stdout else []
    d = json.load(open(rep))
    fmax = None
    for clk, v in d.get('fmax', {}).items():
        fmax = v.get('achieved')
    lc = d.get('utilization', {}).get('ICESTORM_LC', {}).get('used')
    return {'fmax_mhz': round(fmax, 2) if fmax else None, 'lc_placed': lc}, round(dt, 1), []


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--yosys', required=True)
    ap.add_argument('--nextpnr', required=True)
    ap.add_argument('--src', required=True)
    ap.add_argument('--out', required=True)
    ap.add_argument('--adders', default='4,8,16,48')
    ap.add_argument('--full-adders', default='16')
    ap.add_argument('--exact-adders', default='4,16')
    ap.add_argument('--only', default='', help='comma list of designs to run; rows merge into the json')
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    srcs = [os.path.join(a.src, 'su.sv'), os.path.join(a.src, 'synth_top.sv')]
    rows = []
    jobs = [('datapath', int(x)) for x in a.adders.split(',') if x] + \
           [('su', int(x)) for x in a.full_adders.split(',') if x] + \
           [('exact-datapath', int(x)) for x in a.exact_adders.split(',') if x] + [('mul', 0), ('div', 0)]
    out_json = os.path.join(a.out, 'synth-su.json')
    if a.only:
        keep = set(a.only.split(','))
        jobs = [j for j in jobs if j[0] in keep]
        if os.path.exists(out_json):
            rows = [r for r in json.load(open(out_json)) if (r['design'], r['adders']) not in set(jobs)]
    for design, adders in jobs:
        tp, sl = lanes(adders) if adders else (0, 0)
        tag = 'synth-%s-a%d' % (design, adders)
        if design == 'datapath':
            js, st = yosys_stat(a.yosys, srcs, 'su_synth_dp', {'TP': tp, 'SL': sl}, a.out, tag)
        elif design in ('mul', 'div'):
            js, st = yosys_stat(a.yosys, srcs, 'su_synth_' + design, {}, a.out, tag)
        elif design == 'exact-datapath':
            tp = 0  # no TEST lanes: one decision block
            js, st = yosys_stat(a.yosys, srcs, 'su_synth_xdp', {'SL': sl}, a.out, tag)
        else:
            js, st = yosys_stat(a.yosys, srcs, 'su_synth_full', {'ADDERS': adders}, a.out, tag)
        # a logic cell holds one LUT4 and one FF; packing pairs them where it can
        lc_est = max(st['lut'], st['ff'])
        row = {'design': design, 'adders': adders, 'test_lanes': tp, 'split_lanes': sl, 'lut': st['lut'],
               'ff': st['ff'], 'carry': st['carry'], 'bram': st['bram'], 'lc_estimate': lc_est,
               'fits': False, 'fmax_mhz': None, 'yosys_s': st['yosys_s'], 'note': ''}
        if lc_est > HX8K_LC or st['bram'] > HX8K_BRAM:
            row['note'] = 'does not fit the HX8K (%d logic cells): yosys cell counts only' % HX8K_LC
        else:
            res, dt, err = place(a.nextpnr, js, a.out, tag)
            row['nextpnr_s'] = dt
            if res is None:
                row['note'] = ' '.join(err) if err and err[0].startswith('does not fit') else 'nextpnr failed: ' + ' '.join(err)
            else:
                row.update(res)
                row['fits'] = True
        rows.append(row)
        print('synth-su: %-8s adders %3d: %6d LUT %6d FF %4d BRAM  fits %-5s fmax %s MHz  %s'
              % (design, adders, row['lut'], row['ff'], row['bram'], row['fits'], row['fmax_mhz'], row['note']),
              flush=True)
        with open(out_json, 'w') as f:
            json.dump(rows, f, indent=1)
            f.write('\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
