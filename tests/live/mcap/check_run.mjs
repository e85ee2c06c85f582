// Checks a run's run.mcap against the same run's series.csv with the reference readers:
//   node check_run.mjs RUN_FOLDER
// @mcap/core's indexed reader validates the footer, summary, statistics and chunk indexes and
// reads every message (chunk CRCs checked); the statistics must count exactly what was read. Each
// exo/sample_log batch of the accepted writer is decoded with the schema stored in the file
// (omgidl, parsed by @foxglove/omgidl-parser, read by @foxglove/omgidl-serialization as Foxglove
// does) and every record must equal series.csv's row of its k: truth, measurement, disturbance,
// torque, surface and applied torque, to the bit. The live view's channels (CDR with ros2msg
// schemas, read by @foxglove/rosmsg2-serialization as Foxglove does) must equal series.csv at
// their k too. The statuses and the monitor's own channels must decode. Exit 0 if all holds, 1 with the mismatches printed, 2 on usage errors.
import { open, readFile } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import rosmsg from "@foxglove/rosmsg";
import rosmsg2 from "@foxglove/rosmsg2-serialization";

const [folder] = process.argv.slice(2);
if (!folder) {
  console.error("usage: node check_run.mjs RUN_FOLDER");
  process.exit(2);
}
const failures = [];
const check = (ok, what) => {
  if (!ok && failures.length < 40) failures.push(what);
};

// series.csv: the column names and one row per k (numbers as JavaScript parses the text).
const csv = (await readFile(`${folder}/series.csv`, "utf8")).trim().split("\n");
const columns = csv[0].split(",");
const rows = new Map();
for (const line of csv.slice(1)) {
  const values = line.split(",");
  rows.set(Number(values[0]), Object.fromEntries(columns.map((c, i) => [c, Number(values[i])])));
}

const handle = await open(`${folder}/run.mcap`, "r");
const reader = await McapIndexedReader.Initialize({
  readable: new FileHandleReadable(handle),
  decompressHandlers: await loadDecompressHandlers(),
});
check(reader.statistics !== undefined, "no Statistics record in the summary");
check(reader.chunkIndexes.length > 0, "no chunk indexes");

const decoders = new Map(); // channel id -> MessageReader, from the file's own schemas
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (schema && schema.encoding === "omgidl") {
    decoders.set(id, new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))));
  } else if (schema && schema.encoding === "ros2msg") {
    const reader = new rosmsg2.MessageReader(rosmsg.parse(new TextDecoder().decode(schema.data), { ros2: true }));
    decoders.set(id, { readMessage: (data) => reader.readMessage(data) });
  }
}
const logChannels = [...reader.channelsById.values()].filter((c) => c.topic === "exo/sample_log");
check(logChannels.length === 1, `expected one sample-log writer, got ${logChannels.length}`);
check(logChannels[0]?.metadata.get("accepted") === "true", "the sample-log channel is not the accepted writer's");

const same = (got, want, what) => {
  // NaN in the CSV (no command) equals NaN decoded; otherwise exact.
  if (!(Number.isNaN(want) ? Number.isNaN(got) : got === want)) check(false, `${what}: run.mcap ${got}, series.csv ${want}`);
};
// The live view's per-record channels in the file (their CDR field names): series.csv's column of each.
const LIVE_COLUMNS = {
  "/exo/tracking": { x1_ref_rad: "x1_ref_rad", x1_rad: "x1_rad", x3_ref_rad: "x3_ref_rad", x3_rad: "x3_rad",
    e1_rad: (r) => r.x1_rad - r.x1_ref_rad, e3_rad: (r) => r.x3_rad - r.x3_ref_rad, t_s: "t_s" },
  "/exo/disturbances": { d1_nm: "d1_Nm", d2_nm: "d2_Nm", d1_hat_nm: "cascade_d1_Nm", d2_hat_nm: "cascade_d2_Nm" },
  "/exo/torques": { u1_nm: "u1_Nm", u2_nm: "u2_Nm", applied_u1_nm: "applied_u1_Nm", applied_u2_nm: "applied_u2_Nm" },
  "/exo/surfaces": { s1_rad_s: "s1_rad_s", s2_rad_s: "s2_rad_s" },
  "/exo/errors": { e1_rad: (r) => r.x1_rad - r.x1_ref_rad, x1_error_rad: (r) => r.cascade_x1_rad - r.x1_rad,
    x4_error_rad_s: (r) => r.cascade_x4_rad_s - r.x4_rad_s, d1_error_nm: (r) => r.cascade_d1_Nm - r.d1_Nm,
    d2_error_nm: (r) => r.cascade_d2_Nm - r.d2_Nm },
};
let liveMessages = 0;
let read = 0;
let records = 0;
const perChannel = new Map();
let lastLogTime = 0n;
for await (const message of reader.readMessages()) {
  read += 1;
  perChannel.set(message.channelId, (perChannel.get(message.channelId) ?? 0) + 1);
  check(message.logTime >= lastLogTime, `log time goes back at message ${read}`);
  lastLogTime = message.logTime;
  const channel = reader.channelsById.get(message.channelId);
  if (channel.messageEncoding === "json") {
    JSON.parse(new TextDecoder().decode(message.data));
    continue;
  }
  const decoder = decoders.get(message.channelId);
  check(decoder !== undefined, `no decoder for channel ${channel.topic} (${channel.messageEncoding})`);
  if (!decoder) continue;
  const decoded = decoder.readMessage(message.data);
  if (LIVE_COLUMNS[channel.topic]) {
    liveMessages += 1;
    const row = rows.get(Number(decoded.k));
    if (!row) {
      check(false, `${channel.topic} k=${decoded.k} is not in series.csv`);
      continue;
    }
    for (const [field, column] of Object.entries(LIVE_COLUMNS[channel.topic])) {
      const want = typeof column === "function" ? column(row) : row[column];
      same(decoded[field], want, `${channel.topic} k=${decoded.k} ${field}`);
    }
    continue;
  }
  if (channel.topic !== "exo/sample_log") continue;
  for (const r of decoded.samples) {
    records += 1;
    const k = Number(r.truth.seq);
    const row = rows.get(k);
    if (!row) {
      check(false, `record k=${k} is not in series.csv`);
      continue;
    }
    same(r.truth.t_s, row.t_s, `k=${k} t_s`);
    ["x1_rad", "x2_rad_s", "x3_rad", "x4_rad_s"].forEach((c, i) => same(r.truth.x[i], row[c], `k=${k} ${c}`));
    same(r.truth.measured_angles_rad[0], row.y1_rad, `k=${k} y1_rad`);
    same(r.truth.measured_angles_rad[1], row.y3_rad, `k=${k} y3_rad`);
    same(r.truth.disturbance_Nm[0], row.d1_Nm, `k=${k} d1_Nm`);
    same(r.truth.disturbance_Nm[1], row.d2_Nm, `k=${k} d2_Nm`);
    same(r.truth.m2_kg, row.m2_kg, `k=${k} m2_kg`);
    same(r.applied_torque_Nm[0], row.applied_u1_Nm, `k=${k} applied_u1_Nm`);
    same(r.applied_torque_Nm[1], row.applied_u2_Nm, `k=${k} applied_u2_Nm`);
    if (r.command_received) {
      same(r.command.torque_Nm[0], row.u1_Nm, `k=${k} u1_Nm`);
      same(r.command.torque_Nm[1], row.u2_Nm, `k=${k} u2_Nm`);
      same(r.command.sliding_surface[0], row.s1_rad_s, `k=${k} s1_rad_s`);
      same(r.command.sliding_surface[1], row.s2_rad_s, `k=${k} s2_rad_s`);
      if ("cascade_d1_Nm" in row) {
        same(r.command.estimate.d_hat[0], row.cascade_d1_Nm, `k=${k} cascade_d1_Nm`);
        same(r.command.estimate.d_hat[1], row.cascade_d2_Nm, `k=${k} cascade_d2_Nm`);
      }
    } else {
      same(NaN, row.u1_Nm, `k=${k} u1_Nm (no command)`);
    }
  }
}
await handle.close();
const stats = reader.statistics;
check(stats && Number(stats.messageCount) === read, `statistics count ${stats?.messageCount} messages, ${read} read`);
for (const [id, count] of stats?.channelMessageCounts ?? []) {
  check((perChannel.get(id) ?? 0) === Number(count), `channel ${id}: statistics ${count}, read ${perChannel.get(id) ?? 0}`);
}
check(records === rows.size, `${records} records in run.mcap, ${rows.size} rows in series.csv`);
check(liveMessages >= 5 * rows.size, `${liveMessages} messages of the live channels for ${rows.size} records`);
const topics = new Set([...reader.channelsById.values()].map((c) => c.topic));
for (const t of ["exo/process_status", "/exo/monitor/run", "/exo/monitor/clocks", "/exo/monitor/peer_view", "/exo/monitor/run_end",
  "/exo/tracking", "/exo/estimates", "/exo/disturbances", "/exo/errors", "/exo/torques", "/exo/surfaces", "/exo/latency",
  "/exo/loop_histogram", "/exo/monitor"]) {
  check(topics.has(t), `no ${t} channel`);
}
if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  process.exit(1);
}
console.log(`run.mcap: ${read} messages in ${reader.chunkIndexes.length} chunks (${[...topics].length} topics), ` +
  `${records} records equal series.csv's ${rows.size} rows; ${liveMessages} live-channel messages equal it too`);
