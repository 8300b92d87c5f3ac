// Generator of the expected tracks (NOT used by gapf or by CI): runs the reference reader, the npm
// package dji_srt_parser 1.2.4 (MIT, LICENSE beside this file), on each vendored sample and writes
// <sample>.expected.json: the peer's packets with GPS, in file order, unsmoothed (setSmoothing(0)).
//
//   node make_expected.js /path/to/dji_srt_parser_pkg          (run in this folder)
//
// The package's two runtime dependencies (tz-lookup, moment-timezone) only shift its DATE by the
// local time zone; they are stubbed here (no shift), so no npm install is needed.
// Per packet: t_s (the TIMECODE's start, else DATE - first DATE), lat, lon, alt (the peer's
// elevation: ALTITUDE|H, else BAROMETER, else HB; null when none) and peer_numeric_gps: false for a
// packet whose latitude or longitude was not a number in the file (N/A, cut off), which the peer
// fills in from the previous packet.
'use strict';
const Module = require('module');
const fs = require('fs');
const path = require('path');
const pkg = process.argv[2] || '/work/dji_srt_parser_pkg';
const origLoad = Module._load;
Module._load = function (req) {
  if (req === 'tz-lookup') return () => { throw new Error('tz-lookup stubbed'); };
  if (req === 'moment-timezone') return () => ({ utcOffset: () => 0, tz: () => ({ utcOffset: () => 0 }) });
  return origLoad.apply(this, arguments);
};
const parse = require(path.join(pkg, 'index.js'));
console.warn = () => {};
console.error = () => {};

const isNum = v => v !== undefined && v !== null && /^[-\+\d.,]+$/.test(String(v));
const tcSeconds = tc => {
  const m = /(\d+):(\d+):(\d+),(\d+)/.exec(tc);
  return +m[1] * 3600 + +m[2] * 60 + +m[3] + +m[4] / 1000;
};

const samples = fs.readdirSync('.').filter(f => /\.srt$/i.test(f)).sort();
for (const f of samples) {
  const text = fs.readFileSync(f).toString();
  const out = { sample: f, peer: 'dji_srt_parser 1.2.4', smoothing: 0 };
  let p = null;
  try { p = parse(text, f); } catch (e) { p = null; }
  const m = p && p.metadata();
  if (!p || !m || !m.packets) {
    out.peer_result = 'error';
    out.packets = [];
  } else {
    p.setSmoothing(0);
    const meta = p.metadata();
    // The raw packets the peer interprets (it drops those with at most one key), in order.
    const raw = p.rawMetadata().filter(v => Object.keys(v).length > 1);
    const numeric = raw.filter(r => r.GPS || r.RTK || r.latitude !== undefined || r.longitude !== undefined || r.longtitude !== undefined)
      .map(r => {
        if (r.GPS || r.RTK) { const g = r.GPS || r.RTK; return isNum(g[0]) && isNum(g[1]); }
        return isNum(r.latitude) && isNum(r.longitude !== undefined ? r.longitude : r.longtitude);
      });
    const withGps = meta.packets.filter(pk => pk.GPS);
    out.peer_result = withGps.length ? 'packets' : 'no GPS';
    let date0 = null;
    out.packets = withGps.map((pk, i) => {
      if (date0 === null) date0 = pk.DATE;
      const alt = pk.ALTITUDE !== undefined ? pk.ALTITUDE : pk.BAROMETER !== undefined ? pk.BAROMETER : pk.HB !== undefined ? pk.HB : null;
      return {
        t_s: pk.TIMECODE ? tcSeconds(pk.TIMECODE) : (pk.DATE - date0) / 1000,
        lat: pk.GPS.LATITUDE,
        lon: pk.GPS.LONGITUDE,
        alt: isNum(alt) ? alt : null,
        peer_numeric_gps: numeric.length === withGps.length ? numeric[i] : null
      };
    });
  }
  fs.writeFileSync(f.replace(/\.srt$/i, '.expected.json'), JSON.stringify(out, null, 0).replace(/\},\{/g, '},\n{') + '\n');
  console.log(f, out.peer_result, out.packets.length, 'numeric', out.packets.filter(x => x.peer_numeric_gps).length);
}
