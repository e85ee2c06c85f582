// The reference Foxglove WebSocket client (@foxglove/ws-protocol's FoxgloveClient, on Node's `ws`)
// against exo's live server: node client.mjs <path to exo-live-server-fixture>
//
// Starts the fixture, then once per subprotocol (foxglove.websocket.v1, foxglove.sdk.v1): checks
// the negotiated subprotocol, serverInfo and the two advertised channels, subscribes to both,
// receives for a while, decodes every payload (JSON.parse for the json channel; the schema text
// parsed by @foxglove/rosmsg and read by @foxglove/rosmsg2-serialization, as Foxglove Studio does,
// for the cdr channel) and checks it is sample k of the fixture's pattern with timestamp k ms,
// and that each channel arrived decimated to about 60 Hz. The first session also sees
// /exo/withdrawn advertised and then unadvertised (the fixture removes it 300 ms after the first
// client connected); the second is not offered it. Exit 0 when every check holds.
import { startFixture } from "./fixture.mjs";

// The three @foxglove packages are CommonJS: import their module objects whole.
import rosmsg from "@foxglove/rosmsg";
import rosmsg2 from "@foxglove/rosmsg2-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const { parse: parseMessageDefinition } = rosmsg;
const { MessageReader } = rosmsg2;

const SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"];
const RECEIVE_SECONDS = 2.0;
const MAX_RATE_HZ = 60; // the fixture's LiveServerOptions default
const JSON_TOPIC = "/exo/joint_state_json";
const CDR_TOPIC = "/exo/joint_state_cdr";
const WITHDRAWN_TOPIC = "/exo/withdrawn";

let failures = 0;
function check(condition, what) {
  if (!condition) {
    failures += 1;
    console.error(`FAIL: ${what}`);
  }
}


function expectedSample(seq) {
  return { seq, hip_rad: seq * 0.001, knee_rad: seq * -0.002 };
}

function session(port, subprotocol, expectWithdrawal) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}`, [subprotocol]);
    const client = new FoxgloveClient({ ws });
    const received = new Map(); // subscription id -> [{seq, timestamp}]
    const bySubscription = new Map(); // subscription id -> {topic, decode}
    let serverInfo;
    let withdrawnId;
    let withdrawnUnadvertised = false;
    let firstMessageAt;
    let timer;
    const fail = (error) => {
      clearTimeout(timer);
      ws.close();
      reject(error);
    };
    const overall = setTimeout(() => fail(new Error(`${subprotocol}: no data within 10 s`)), 10_000);

    client.on("error", (error) => fail(error));
    client.on("open", () => {
      check(ws.protocol === subprotocol, `${subprotocol}: negotiated "${ws.protocol}"`);
    });
    client.on("serverInfo", (info) => {
      serverInfo = info;
      check(info.name === "exo-live-server-fixture", `${subprotocol}: serverInfo name "${info.name}"`);
      check(Array.isArray(info.capabilities), `${subprotocol}: serverInfo capabilities`);
    });
    client.on("unadvertise", (ids) => {
      check(withdrawnId !== undefined && ids.length === 1 && ids[0] === withdrawnId, `${subprotocol}: unadvertise ${ids}`);
      withdrawnUnadvertised = true;
    });
    client.on("advertise", (channels) => {
      check(serverInfo !== undefined, `${subprotocol}: serverInfo before advertise`);
      const withdrawn = channels.find((c) => c.topic === WITHDRAWN_TOPIC);
      check((withdrawn !== undefined) === expectWithdrawal, `${subprotocol}: ${WITHDRAWN_TOPIC} advertised: ${withdrawn !== undefined}`);
      withdrawnId = withdrawn?.id;
      const json = channels.find((c) => c.topic === JSON_TOPIC);
      const cdr = channels.find((c) => c.topic === CDR_TOPIC);
      check(json && json.encoding === "json" && json.schemaEncoding === "jsonschema", `${subprotocol}: json channel`);
      check(cdr && cdr.encoding === "cdr" && cdr.schemaEncoding === "ros2msg", `${subprotocol}: cdr channel`);
      if (!json || !cdr) return fail(new Error(`${subprotocol}: channels missing from advertise`));
      const schema = JSON.parse(json.schema);
      check(schema.properties && schema.properties.hip_rad, `${subprotocol}: JSON schema names hip_rad`);
      const reader = new MessageReader(parseMessageDefinition(cdr.schema, { ros2: true }));
      const decoder = new TextDecoder();
      const jsonId = client.subscribe(json.id);
      const cdrId = client.subscribe(cdr.id);
      bySubscription.set(jsonId, { topic: JSON_TOPIC, decode: (view) => JSON.parse(decoder.decode(view)) });
      bySubscription.set(cdrId, {
        topic: CDR_TOPIC,
        decode: (view) => reader.readMessage(new Uint8Array(view.buffer, view.byteOffset, view.byteLength)),
      });
      received.set(jsonId, []);
      received.set(cdrId, []);
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const subscription = bySubscription.get(subscriptionId);
      check(subscription !== undefined, `${subprotocol}: message for unknown subscription ${subscriptionId}`);
      if (!subscription) return;
      const sample = subscription.decode(data);
      const expected = expectedSample(sample.seq);
      for (const key of ["hip_rad", "knee_rad"]) {
        check(sample[key] === expected[key], `${subprotocol} ${subscription.topic} seq ${sample.seq}: ${key} ${sample[key]} != ${expected[key]}`);
      }
      check(timestamp === BigInt(sample.seq) * 1_000_000n, `${subprotocol} ${subscription.topic}: timestamp ${timestamp} for seq ${sample.seq}`);
      received.get(subscriptionId).push({ seq: sample.seq, at: performance.now() });
      if (firstMessageAt === undefined) {
        firstMessageAt = performance.now();
        timer = setTimeout(() => {
          clearTimeout(overall);
          ws.close();
          check(withdrawnUnadvertised === expectWithdrawal, `${subprotocol}: ${WITHDRAWN_TOPIC} unadvertised: ${withdrawnUnadvertised}`);
          resolve({ received, bySubscription, seconds: (performance.now() - firstMessageAt) / 1000 });
        }, RECEIVE_SECONDS * 1000);
      }
    });
  });
}

async function main() {
  const binary = process.argv[2];
  if (!binary) {
    console.error("usage: node client.mjs <path to exo-live-server-fixture>");
    process.exit(2);
  }
  const fixture = startFixture(binary);
  try {
    const port = await fixture.port;
    for (const [index, subprotocol] of SUBPROTOCOLS.entries()) {
      const { received, bySubscription, seconds } = await session(port, subprotocol, index === 0);
      for (const [id, samples] of received) {
        const topic = bySubscription.get(id).topic;
        const seqs = samples.map((s) => s.seq);
        const rate = samples.length / seconds;
        console.log(`${subprotocol} ${topic}: ${samples.length} messages in ${seconds.toFixed(3)} s (${rate.toFixed(1)} Hz), seq ${seqs[0]}..${seqs.at(-1)}`);
        // At most one per 1/60 s, the first counted too; at least half of that on a loaded host.
        check(samples.length <= Math.floor(seconds * MAX_RATE_HZ) + 2, `${subprotocol} ${topic}: ${samples.length} messages exceed ${MAX_RATE_HZ} Hz`);
        check(samples.length >= seconds * MAX_RATE_HZ * 0.5, `${subprotocol} ${topic}: only ${samples.length} messages`);
        check(seqs.every((s, i) => i === 0 || s > seqs[i - 1]), `${subprotocol} ${topic}: sequence not increasing`);
        // 1 kHz thinned to 60 Hz: consecutive messages skip samples (the newest of each interval is sent).
        const gaps = seqs.slice(1).map((s, i) => s - seqs[i]);
        const meanGap = gaps.reduce((a, b) => a + b, 0) / Math.max(gaps.length, 1);
        check(meanGap > 10, `${subprotocol} ${topic}: mean seq gap ${meanGap.toFixed(1)} (expected ~16.7)`);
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
  console.log("foxglove reference client: every check passed");
}

main().catch((error) => {
  console.error(`FAIL: ${error.stack ?? error}`);
  process.exit(1);
});
