// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
'use strict';
// An independent MAVLink peer for the sarrt link (node-mavlink from npm,
// pinned in package-lock.json, installed by tools/setup). The sarrt dialect
// is read from hil/mavlink/sarrt.xml: field offsets from the wire order and
// CRC_EXTRA by node-mavlink's generator (calculateCrcExtra), not by our code.
//   node peer.js decode CAPTURE.bin EXPECTED.jsonl   frames a C++ run captured; every field compared
//   node peer.js drive PORT CRC32 SIZE CELLS         a short mission against sar-node (udpin) on 127.0.0.1:PORT
const fs = require('fs');
const path = require('path');
const dgram = require('dgram');
const { PassThrough } = require('stream');
const ml = require('node-mavlink');
const { calculateCrcExtra } = require('mavlink-mappings-gen/dist/generator/utils');

const SIZES = { uint64_t: 8, int64_t: 8, double: 8, uint32_t: 4, int32_t: 4, float: 4, uint16_t: 2, int16_t: 2, uint8_t: 1, int8_t: 1, char: 1 };

function loadDialect(xmlPath) {
  const xml = fs.readFileSync(xmlPath, 'utf8');
  const out = {};
  for (const m of xml.matchAll(/<message id="(\d+)" name="(\w+)">([\s\S]*?)<\/message>/g)) {
    const id = Number(m[1]), name = m[2];
    const fields = [];
    for (const f of m[3].matchAll(/<field type="(\w+)(?:\[(\d+)\])?" name="(\w+)"/g)) {
      const len = f[2] ? Number(f[2]) : 0;
      fields.push({ name: f[3], type: f[1], size: SIZES[f[1]], len });
    }
    const wire = [...fields].sort((a, b) => b.size - a.size);  // stable: the MAVLink wire order
    let off = 0;
    for (const f of wire) { f.offset = off; off += f.size * (f.len || 1); }
    const magic = calculateCrcExtra(name, fields.map(f => ({ extension: false, itemType: f.type, fieldSize: f.size,
      arrayLength: f.len || undefined, source: { type: f.len ? `${f.type}[${f.len}]` : f.type, name: f.name } })));
    class Msg extends ml.MavLinkData {}
    Msg.MSG_ID = id; Msg.MSG_NAME = name; Msg.PAYLOAD_LENGTH = off; Msg.MAGIC_NUMBER = magic;
    Msg.FIELDS = wire.map(f => new ml.MavLinkPacketField(f.name, f.name, f.offset, false, f.size,
      f.len ? `${f.type}[]` : f.type, '', f.len || 0));
    ml.registerCustomMessageMagicNumber(String(id), magic);
    out[id] = { name, cls: Msg, fields, magic, length: off };
  }
  return out;
}

const DIALECT = loadDialect(path.join(__dirname, '..', 'mavlink', 'sarrt.xml'));
const REGISTRY = { ...ml.minimal.REGISTRY, ...ml.common.REGISTRY };
for (const id of Object.keys(DIALECT)) REGISTRY[id] = DIALECT[id].cls;

function decoder(onPacket, counters) {
  const input = new PassThrough();
  const splitter = new ml.MavLinkPacketSplitter({}, { onCrcError: () => { counters.crc_errors++; } });
  input.pipe(splitter).pipe(new ml.MavLinkPacketParser()).on('data', onPacket);
  return input;
}

function fieldsOf(packet) {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return null;
  return packet.protocol.data(packet.payload, clazz);
}

function same(a, b) {
  if (Array.isArray(b)) return Array.isArray(a) && a.length === b.length && a.every((x, i) => same(x, b[i]));
  if (typeof a === 'bigint') return a === BigInt(b);
  if (typeof b === 'number' && typeof a === 'number') return Math.fround(a) === Math.fround(b) || a === b;
  return a === b;
}

function decode(capture, expectedPath) {
  const expected = fs.readFileSync(expectedPath, 'utf8').trim().split('\n').filter(Boolean).map(l => JSON.parse(l));
  const counters = { crc_errors: 0, frames: 0, checked_fields: 0, mismatches: 0, unknown: 0 };
  const got = [];
  return new Promise(resolve => {
    const input = decoder(p => got.push(p), counters);
    input.end(fs.readFileSync(capture));
    setTimeout(() => {
      counters.frames = got.length;
      if (got.length !== expected.length) {
        console.error(`frames: node-mavlink ${got.length}, expected ${expected.length}`);
        counters.mismatches++;
      }
      for (let i = 0; i < Math.min(got.length, expected.length); i++) {
        const p = got[i], e = expected[i];
        for (const k of ['msgid', 'seq', 'sysid', 'compid'])
          if (p.header[k] !== e[k]) { counters.mismatches++; console.error(`frame ${i}: ${k} ${p.header[k]} != ${e[k]}`); }
        const d = fieldsOf(p);
        if (!d) { counters.unknown++; continue; }
        for (const [k, v] of Object.entries(e.fields)) {
          counters.checked_fields++;
          if (!same(d[k], v)) { counters.mismatches++; console.error(`frame ${i} (${p.header.msgid}): ${k} ${d[k]} != ${v}`); }
        }
      }
      console.log(JSON.stringify(counters));
      resolve(counters.crc_errors === 0 && counters.mismatches === 0 && counters.unknown === 0 && got.length > 0 ? 0 : 1);
    }, 200);
  });
}

function drive(port, crc, size, cells) {
  const sock = dgram.createSocket('udp4');
  const proto = new ml.MavLinkProtocolV2(1, 1);  // the autopilot 1/1, as sar-hil
  let seq = 0;
  const sendMsg = (id, values) => {
    const m = new DIALECT[id].cls();
    for (const f of DIALECT[id].fields) m[f.name] = f.len ? new Array(f.len).fill(0) : (f.type.endsWith('64_t') ? 0n : 0);
    Object.assign(m, values, { target_system: 1, target_component: 191 });
    sock.send(proto.serialize(m, seq++ & 255), port, '127.0.0.1');
  };
  const counters = { crc_errors: 0, decisions: 0, heartbeats: 0, node_identity_ok: true, failures: 0 };
  let state = 'begin', nextId = 0, lastSend = 0, pending = null;
  const begin = { seed: 1n, size, crc32: crc, plan_iters: 300, update_iters: 3, strategy: 3 };
  const input = decoder(p => {
    const h = p.header;
    if (h.sysid !== 1 || h.compid !== 191) return;
    const d = fieldsOf(p);
    if (h.msgid === 0) {
      counters.heartbeats++;
      if (d.type !== 18 || d.autopilot !== 8) counters.node_identity_ok = false;
    } else if (h.msgid === 52504 && state === 'begin' && d.crc32 === crc && d.state === 1) {
      state = 'run';
      pending = { obs_id: 0, cell: 0, detected: 0, injured: 0, time_min: 0, explored_fraction: 1, kind: 2 };
      sendMsg(52500, pending); lastSend = Date.now();
    } else if (h.msgid === 52501 && state === 'run' && d.obs_id === nextId) {
      counters.decisions++;
      if (d.status !== 0 || d.cell < 0 || d.cell >= cells || d.target_system !== 1 || d.target_component !== 1) counters.failures++;
      nextId++;
      if (counters.decisions >= 6) { state = 'done'; return; }
      pending = { obs_id: nextId, cell: d.cell, detected: 0, injured: 0, time_min: nextId, explored_fraction: 1, kind: 0 };
      sendMsg(52500, pending); lastSend = Date.now();
    }
  }, counters);
  sock.on('message', b => input.write(b));
  return new Promise(resolve => {
    const timer = setInterval(() => {
      if (state === 'begin') sendMsg(52502, begin);
      else if (state === 'run' && Date.now() - lastSend > 500) { sendMsg(52500, pending); lastSend = Date.now(); }
    }, 200);
    const finish = rc => { clearInterval(timer); sock.close(); console.log(JSON.stringify(counters)); resolve(rc); };
    const poll = setInterval(() => {
      if (state === 'done' && counters.heartbeats > 0) {
        clearInterval(poll);
        finish(counters.failures === 0 && counters.crc_errors === 0 && counters.node_identity_ok ? 0 : 1);
      }
    }, 50);
    setTimeout(() => { clearInterval(poll); console.error(`timed out in state ${state}`); finish(1); }, 60000);
  });
}

async function main() {
  const [mode, ...a] = process.argv.slice(2);
  let rc = 2;
  if (mode === 'decode' && a.length === 2) rc = await decode(a[0], a[1]);
  else if (mode === 'drive' && a.length === 4) rc = await drive(Number(a[0]), Number(a[1]) >>> 0, Number(a[2]), Number(a[3]));
  else if (mode === 'dialect') { for (const [id, m] of Object.entries(DIALECT)) console.log(id, m.name, m.length, m.magic); rc = 0; }
  else console.error('usage: peer.js decode CAPTURE EXPECTED | drive PORT CRC32 SIZE CELLS | dialect');
  process.exit(rc);
}
main();
