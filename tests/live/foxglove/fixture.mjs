// Shared by the fixture-based reference-client tests (client.mjs, channels_client.mjs): starts a
// C++ fixture that serves on an ephemeral port and prints "port N", and resolves N.
import { spawn } from "node:child_process";
import { createInterface } from "node:readline";

export function startFixture(binary) {
  const child = spawn(binary, ["60"], { stdio: ["pipe", "pipe", "inherit"] });
  const port = new Promise((resolve, reject) => {
    const lines = createInterface({ input: child.stdout });
    lines.on("line", (line) => {
      const match = /^port (\d+)$/.exec(line);
      if (match) resolve(Number(match[1]));
    });
    child.on("exit", (code) => reject(new Error(`fixture exited early with code ${code}`)));
    child.on("error", reject);
  });
  return { child, port };
}
