// The reference Foxglove client (@foxglove/ws-protocol) against a real run's exo-monitor --live:
//   node run_client.mjs record PORT OUT.json     while the run runs: two sessions, one per
//        subprotocol (foxglove.websocket.v1, then foxglove.sdk.v1), each subscribing to every
//        channel in both encodings for 2 s, decoding CDR with the advertised ros2msg schema
//        (@foxglove/rosmsg2-serialization, as Foxglove Studio does) and JSON with JSON.parse.
//   node run_client.mjs watch PORT SECONDS  one session on every channel (a benchmark's load).
//   node run_client.mjs check RUN_FOLDER OUT.json  after the run: every per-sample message equals
//        the same run's series.csv at its k (to the bit; null = nan), each encoding the same
//        values, every channel arrived decimated (at most 60 messages/s, fewer than the records),
//        and the status channel named every role.
import { readFile, writeFile } from "node:fs/promises";
import rosmsg from "@foxglove/rosmsg";
import rosmsg2 from "@foxglove/rosmsg2-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const { MessageReader } = rosmsg2;
const SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"];
const SESSION_S = 2.0;
const MAX_RATE_HZ = 60;

function session(port, subprotocol, seconds = SESSION_S) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}`, [subprotocol]);
    const client = new FoxgloveClient({ ws });
    const subs = new Map();
    const messages = [];
    let negotiated;
    ws.on("open", () => {
      negotiated = ws.protocol;
      setTimeout(() => {
        ws.close();
      }, seconds * 1000);
    });
    ws.on("close", () => resolve({ subprotocol, negotiated, messages }));
    client.on("error", reject);
    client.on("advertise", (channels) => {
      for (const c of channels) {
        if (!c.topic.startsWith("/exo/")) continue;
        const decode = c.encoding === "cdr"
          ? ((reader) => (v) => reader.readMessage(new Uint8Array(v.buffer, v.byteOffset, v.byteLength)))(
              new MessageReader(rosmsg.parse(c.schema, { ros2: true })))
          : (v) => JSON.parse(new TextDecoder().decode(v));
        subs.set(client.subscribe(c.id), { topic: c.topic, encoding: c.encoding, decode });
      }
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const s = subs.get(subscriptionId);
      const m = s.decode(data);
      // BigInt fields (uint64 in CDR) as numbers: the values here stay below 2^53.
      const plain = JSON.parse(JSON.stringify(m, (_, v) => (typeof v === "bigint" ? Number(v) : v)));
      messages.push({ topic: s.topic, encoding: s.encoding, at_ms: Date.now(), timestamp: Number(timestamp), m: plain });
    });
  });
}

// The series.csv column of each per-sample field (the JSON names; CDR has them in lower case).
const COLUMN = {
  x1_hat_rad: "cascade_x1_rad", x2_hat_rad_s: "cascade_x2_rad_s", x3_hat_rad: "cascade_x3_rad",
  x4_hat_rad_s: "cascade_x4_rad_s", d1_hat_Nm: "cascade_d1_Nm", d2_hat_Nm: "cascade_d2_Nm",
};
const DERIVED = {
  e1_rad: (r) => r.x1_rad - r.x1_ref_rad, e3_rad: (r) => r.x3_rad - r.x3_ref_rad,
  x1_error_rad: (r) => r.cascade_x1_rad - r.x1_rad, x2_error_rad_s: (r) => r.cascade_x2_rad_s - r.x2_rad_s,
  x3_error_rad: (r) => r.cascade_x3_rad - r.x3_rad, x4_error_rad_s: (r) => r.cascade_x4_rad_s - r.x4_rad_s,
  d1_error_Nm: (r) => r.cascade_d1_Nm - r.d1_Nm, d2_error_Nm: (r) => r.cascade_d2_Nm - r.d2_Nm,
};
const PER_SAMPLE = ["tracking", "estimates", "disturbances", "errors", "torques", "surfaces", "latency"];

async function check(folder, outPath) {
  const failures = [];
  const fail = (what) => failures.length < 40 && failures.push(what);
  const csv = (await readFile(`${folder}/series.csv`, "utf8")).trim().split("\n");
  const columns = csv[0].split(",");
  const rows = new Map(csv.slice(1).map((line) => {
    const v = line.split(",").map(Number);
    return [v[0], Object.fromEntries(columns.map((c, i) => [c, v[i]]))];
  }));
  const sessions = JSON.parse(await readFile(outPath, "utf8"));
  let compared = 0;
  for (const s of sessions) {
    if (s.negotiated !== s.subprotocol) fail(`asked ${s.subprotocol}, negotiated ${s.negotiated}`);
    const byTopic = new Map();
    for (const msg of s.messages) {
      if (!byTopic.has(msg.topic)) byTopic.set(msg.topic, []);
      byTopic.get(msg.topic).push(msg);
    }
    for (const name of PER_SAMPLE) {
      for (const topic of [`/exo/${name}`, `/exo/${name}/json`]) {
        const got = byTopic.get(topic) ?? [];
        if (got.length < 10) fail(`${s.subprotocol} ${topic}: ${got.length} messages in ${SESSION_S} s`);
        const rate = got.length / SESSION_S;
        if (rate > MAX_RATE_HZ * 1.15 + 1) fail(`${s.subprotocol} ${topic}: ${rate.toFixed(1)}/s, more than ${MAX_RATE_HZ}/s`);
        const ks = got.map((g) => g.m.k);
        if (ks.length > 2 && ks[ks.length - 1] - ks[0] < 2 * (ks.length - 1)) fail(`${topic}: not decimated (k ${ks[0]}..${ks.at(-1)} in ${ks.length})`);
        for (const g of got) {
          const row = rows.get(g.m.k);
          if (!row) { fail(`${topic} k=${g.m.k}: not in series.csv`); continue; }
          if (g.timestamp !== Math.round(row.t_s * 1e9)) fail(`${topic} k=${g.m.k}: timestamp ${g.timestamp}, t_s ${row.t_s}`);
          for (const [field, value] of Object.entries(g.m)) {
            const jsonName = Object.keys({ ...COLUMN, ...DERIVED, ...row }).find((c) => c.toLowerCase() === field.toLowerCase()) ?? field;
            let want;
            if (jsonName in DERIVED) want = DERIVED[jsonName](row);
            else if (jsonName in COLUMN) want = row[COLUMN[jsonName]];
            else if (jsonName in row) want = row[jsonName];
            else continue;  // latency fields: not series.csv columns
            const same = value === null || Number.isNaN(value) ? Number.isNaN(want) : value === want;
            if (!same) fail(`${topic} k=${g.m.k} ${field}: live ${value}, series.csv ${want}`);
            compared += 1;
          }
        }
      }
    }
    const roles = new Set((byTopic.get("/exo/status/json") ?? []).map((g) => g.m.role));
    for (const role of ["plant", "observer", "controller", "monitor"]) {
      if (!roles.has(role)) fail(`${s.subprotocol}: no status of ${role} (got ${[...roles]})`);
    }
    for (const t of ["/exo/loop_histogram", "/exo/monitor", "/exo/status"]) {
      if (!(byTopic.get(t) ?? []).length) fail(`${s.subprotocol}: nothing on ${t}`);
    }
  }
  if (failures.length) {
    for (const f of failures) console.error(`FAIL: ${f}`);
    process.exit(1);
  }
  console.log(`live: ${sessions.map((s) => `${s.subprotocol} ${s.messages.length} messages`).join(", ")}; ` +
    `${compared} values equal series.csv`);
}

const [command, a, b] = process.argv.slice(2);
if (command === "watch") {
  // One client on every channel for b seconds (a benchmark's load): how much it received.
  const s = await session(Number(a), SUBPROTOCOLS[0], Number(b));
  console.log(`${s.messages.length} messages in ${b} s on ${new Set(s.messages.map((m) => m.topic)).size} topics`);
} else if (command === "record") {
  const sessions = [];
  for (const p of SUBPROTOCOLS) sessions.push(await session(Number(a), p));
  await writeFile(b, JSON.stringify(sessions));
} else if (command === "check") {
  await check(a, b);
} else {
  console.error("usage: node run_client.mjs record PORT OUT.json | check RUN_FOLDER OUT.json");
  process.exit(2);
}
