// The reference Foxglove WebSocket client (@foxglove/ws-protocol's FoxgloveClient, on Node's `ws`)
// against exo's live channels (components/live_channels, published by LivePublisher):
//   node channels_client.mjs <path to exo-live-channels-fixture>
//
// Checks that every channel of the contract is advertised twice (/exo/<name>: cdr, ros2msg,
// exo_live/msg/<Name>; /exo/<name>/json: json, jsonschema, exo_live/<Name>), subscribes to all of
// them, decodes every CDR message with its advertised ros2msg schema (@foxglove/rosmsg +
// @foxglove/rosmsg2-serialization, as Foxglove Studio does) and every JSON one with JSON.parse,
// (the errors channel included) and checks each value against the fixture's pattern (live_channels_fixture.cpp), recomputed
// here with the same double arithmetic, so equal means equal bits. Exit 0 when every check holds.
import { startFixture } from "./fixture.mjs";

import rosmsg from "@foxglove/rosmsg";
import rosmsg2 from "@foxglove/rosmsg2-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const { parse: parseMessageDefinition } = rosmsg;
const { MessageReader } = rosmsg2;

const RECEIVE_SECONDS = 2.5;
const CHANNELS = {
  tracking: "Tracking",
  estimates: "Estimates",
  disturbances: "Disturbances",
  errors: "Errors",
  torques: "Torques",
  surfaces: "Surfaces",
  latency: "Latency",
  loop_histogram: "LoopHistogram",
  status: "Status",
  monitor: "Monitor",
};
const PER_RECORD = new Set(["tracking", "estimates", "disturbances", "errors", "torques", "surfaces", "latency"]);

let failures = 0;
function check(condition, what) {
  if (!condition) {
    failures += 1;
    if (failures <= 40) console.error(`FAIL: ${what}`);
  }
}


// The fixture's record k, field by field (null: unknown, a NaN on the CDR side).
function expectedRecord(k) {
  const t = k * 0.001;
  const x = [t * 0.5, t * -0.25, t * 0.75, 1.0 / (k + 1)];
  const ref = [t * 0.4, t * 0.8];
  const commanded = k % 3 !== 1;
  const known = (v) => (commanded ? v : null);
  const u = [t * 3.0, t * -3.0];
  return {
    tracking: { k, t_s: t, x1_ref_rad: ref[0], x1_rad: x[0], e1_rad: x[0] - ref[0], x3_ref_rad: ref[1], x3_rad: x[2], e3_rad: x[2] - ref[1] },
    estimates: {
      k, t_s: t, x1_rad: x[0], x2_rad_s: x[1], x3_rad: x[2], x4_rad_s: x[3],
      x1_hat_rad: known(x[0] + 0.001), x2_hat_rad_s: known(x[1] + 0.001), x3_hat_rad: known(x[2] + 0.001), x4_hat_rad_s: known(x[3] + 0.001),
    },
    disturbances: { k, t_s: t, d1_Nm: t * 2.0, d2_Nm: -t, d1_hat_Nm: known(t * 2.0 + 0.01), d2_hat_Nm: known(-t - 0.01) },
    // x̂ − x and d̂ − d in the same double arithmetic as the C++ (x̂ = x + 0.001, d̂ = d ± 0.01).
    errors: {
      k, t_s: t, e1_rad: x[0] - ref[0], e3_rad: x[2] - ref[1],
      x1_error_rad: known((x[0] + 0.001) - x[0]), x2_error_rad_s: known((x[1] + 0.001) - x[1]),
      x3_error_rad: known((x[2] + 0.001) - x[2]), x4_error_rad_s: known((x[3] + 0.001) - x[3]),
      d1_error_Nm: known((t * 2.0 + 0.01) - t * 2.0), d2_error_Nm: known((-t - 0.01) - -t),
    },
    torques: {
      k, t_s: t, u1_Nm: known(u[0]), u2_Nm: known(u[1]),
      applied_u1_Nm: commanded ? u[0] * 0.5 : 0, applied_u2_Nm: commanded ? u[1] * 0.5 : 0,
      torque_saturated: commanded && k % 7 === 0 ? 1 : 0, safe_stage: commanded ? 0 : 1,
    },
    surfaces: { k, t_s: t, s1_rad_s: known(t * 0.1), s2_rad_s: known(t * -0.1) },
    latency: {
      k, t_s: t, loop_round_trip_us: commanded ? (100000 + k) / 1000 : null,
      command_received: commanded ? 1 : 0, command_on_time: commanded && k % 4 !== 0 ? 1 : 0,
      deadline_misses: Math.floor(k / 100), watchdog_trips: Math.floor(k / 1000),
    },
  };
}

// Object.is: -0 and NaN compare by value; null expected = NaN (CDR) or null (JSON).
function sameValue(actual, expected, encoding) {
  if (expected === null) return encoding === "cdr" ? Number.isNaN(actual) : actual === null;
  if (typeof actual === "bigint") return actual === BigInt(expected);
  return Object.is(actual, expected);
}

function toNumber(v) {
  return typeof v === "bigint" ? Number(v) : v;
}

function checkMessage(name, encoding, message, timestamp, seen) {
  const where = `${encoding} /exo/${name}`;
  if (PER_RECORD.has(name)) {
    const k = toNumber(message.k);
    const expected = expectedRecord(k)[name];
    // ROS 2 field names are lower case: d1_Nm is d1_nm in the cdr encoding.
    const key = (field) => (encoding === "cdr" ? field.toLowerCase() : field);
    check(Object.keys(message).join() === Object.keys(expected).map(key).join(), `${where}: fields ${Object.keys(message)}`);
    for (const [field, value] of Object.entries(expected)) {
      check(sameValue(message[key(field)], value, encoding), `${where} k ${k}: ${field} ${message[key(field)]} != ${value}`);
    }
    check(timestamp === BigInt(Math.round(k * 0.001 * 1e9)), `${where} k ${k}: timestamp ${timestamp}`);
    if (k % 3 === 1) seen.unknown.add(`${encoding} ${name}`);
    return;
  }
  if (name === "loop_histogram") {
    const samples = toNumber(message.samples);
    const counts = Array.from(message.counts, toNumber);
    const upper = Array.from(message.bin_upper_us);
    check(samples > 0 && counts.reduce((a, b) => a + b, 0) === samples, `${where}: counts add up to ${samples}`);
    check(counts.length === upper.length && counts.length > 0 && counts.length <= 64, `${where}: ${counts.length} bins`);
    check(upper.every((u, i) => i === 0 || u > upper[i - 1]), `${where}: bin edges increase`);
    check(message.p50_us <= message.p99_us && message.p99_us <= message.max_us, `${where}: p50 <= p99 <= max`);
    // Round trips are 100000 + k ns, k < 60000: 100 µs to 160 µs.
    check(message.p50_us >= 100 && message.max_us < 160 && upper[0] > 100, `${where}: range ${message.p50_us}..${message.max_us}`);
    check(timestamp === BigInt(Math.round(message.t_s * 1e9)), `${where}: timestamp ${timestamp} for t_s ${message.t_s}`);
  } else if (name === "status") {
    check(message.role === "plant", `${where}: role "${message.role}"`);
    check(message.state === "RUNNING", `${where}: state "${message.state}"`);
    check(message.realtime_settings === 'fifo=80 "quoted" back\\slash', `${where}: realtime_settings "${message.realtime_settings}"`);
    check(toNumber(message.pid) === 4242, `${where}: pid ${message.pid}`);
    check(toNumber(message.samples_processed) % 100 === 0, `${where}: samples_processed ${message.samples_processed}`);
    for (const field of ["deadline_misses", "lost_samples", "watchdog_trips", "failed_writes", "foreign_inputs", "safe_stage", "estop_engaged"]) {
      check(toNumber(message[field]) === 0, `${where}: ${field} ${message[field]}`);
    }
  } else if (name === "monitor") {
    const rows = toNumber(message.rows);
    check(rows % 100 === 0 && rows > 0, `${where}: rows ${rows}`);
    check(toNumber(message.samples_lost) === Math.floor(rows / 3), `${where}: samples_lost ${message.samples_lost}`);
    check(toNumber(message.expected_samples) === 30000, `${where}: expected_samples ${message.expected_samples}`);
    check(toNumber(message.live_clients) >= 1, `${where}: live_clients ${message.live_clients}`);
    check(timestamp === BigInt(Math.round((rows - 1) * 0.001 * 1e9)), `${where}: timestamp ${timestamp} for rows ${rows}`);
  }
}

function session(port) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}`, ["foxglove.websocket.v1"]);
    const client = new FoxgloveClient({ ws });
    const bySubscription = new Map(); // subscription id -> {name, encoding, decode, count}
    const seen = { unknown: new Set() };
    let timer;
    const overall = setTimeout(() => {
      ws.close();
      reject(new Error("no data within 15 s"));
    }, 15_000);
    client.on("error", (error) => reject(error));
    client.on("advertise", (channels) => {
      const decoder = new TextDecoder();
      for (const [name, typeName] of Object.entries(CHANNELS)) {
        const cdr = channels.find((c) => c.topic === `/exo/${name}`);
        const json = channels.find((c) => c.topic === `/exo/${name}/json`);
        check(cdr && cdr.encoding === "cdr" && cdr.schemaEncoding === "ros2msg" && cdr.schemaName === `exo_live/msg/${typeName}`,
          `/exo/${name}: advertised ${JSON.stringify(cdr && { ...cdr, schema: undefined })}`);
        check(json && json.encoding === "json" && json.schemaEncoding === "jsonschema" && json.schemaName === `exo_live/${typeName}`,
          `/exo/${name}/json: advertised ${JSON.stringify(json && { ...json, schema: undefined })}`);
        if (!cdr || !json) continue;
        const schema = JSON.parse(json.schema);
        check(schema.type === "object" && schema.title === `exo_live/${typeName}`, `/exo/${name}/json: JSON Schema ${json.schema}`);
        const reader = new MessageReader(parseMessageDefinition(cdr.schema, { ros2: true }));
        // The ros2msg fields and the JSON Schema's properties are the same list (ros2msg: in lower case).
        const fields = parseMessageDefinition(cdr.schema, { ros2: true })[0].definitions.map((d) => d.name);
        const lower = schema.required.map((f) => f.toLowerCase()).join();
        check(fields.join() === lower && Object.keys(schema.properties).join() === schema.required.join(),
          `/exo/${name}: ros2msg fields ${fields} vs JSON Schema ${schema.required}`);
        bySubscription.set(client.subscribe(cdr.id), {
          name, encoding: "cdr", count: 0,
          decode: (view) => reader.readMessage(new Uint8Array(view.buffer, view.byteOffset, view.byteLength)),
        });
        bySubscription.set(client.subscribe(json.id), {
          name, encoding: "json", count: 0, decode: (view) => JSON.parse(decoder.decode(view)),
        });
      }
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const s = bySubscription.get(subscriptionId);
      check(s !== undefined, `message for unknown subscription ${subscriptionId}`);
      if (!s) return;
      let message;
      try {
        message = s.decode(data);
      } catch (error) {
        check(false, `${s.encoding} /exo/${s.name}: cannot decode: ${error}`);
        return;
      }
      s.count += 1;
      checkMessage(s.name, s.encoding, message, timestamp, seen);
      if (timer === undefined) {
        timer = setTimeout(() => {
          clearTimeout(overall);
          ws.close();
          resolve({ bySubscription, seen });
        }, RECEIVE_SECONDS * 1000);
      }
    });
  });
}

async function main() {
  const binary = process.argv[2];
  if (!binary) {
    console.error("usage: node channels_client.mjs <path to exo-live-channels-fixture>");
    process.exit(2);
  }
  const fixture = startFixture(binary);
  try {
    const port = await fixture.port;
    const { bySubscription, seen } = await session(port);
    check(bySubscription.size === 2 * Object.keys(CHANNELS).length, `${bySubscription.size} subscriptions`);
    for (const s of bySubscription.values()) {
      console.log(`${s.encoding} /exo/${s.name}: ${s.count} messages`);
      check(s.count > 0, `${s.encoding} /exo/${s.name}: no message`);
    }
    // A third of the records have no command: their unknowns were seen as NaN (cdr) and null (json).
    for (const encoding of ["cdr", "json"]) {
      for (const name of ["estimates", "surfaces", "latency"]) {
        check(seen.unknown.has(`${encoding} ${name}`), `${encoding} /exo/${name}: no record without its command seen`);
      }
    }
  } finally {
    fixture.child.stdin.end();
  }
  const code = fixture.child.exitCode ?? (await new Promise((resolve) => fixture.child.on("exit", (c) => resolve(c))));
  check(code === 0, `fixture exit code ${code}`);
  if (failures > 0) {
    console.error(`${failures} check(s) failed`);
    process.exit(1);
  }
  console.log("foxglove reference client: every live channel decoded and checked");
}

main().catch((error) => {
  console.error(`FAIL: ${error.stack ?? error}`);
  process.exit(1);
});
