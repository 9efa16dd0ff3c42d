// node cmake/check-node-packages.mjs <folder>: whether the packages the
// folder's package-lock.json pins are installed in its node_modules at
// those versions (what `npm ci` installs). Prints what is missing and exits
// 1 if anything is.
import { readFileSync } from "node:fs";
import { join } from "node:path";

const folder = process.argv[2];
const lock = JSON.parse(readFileSync(join(folder, "package-lock.json"), "utf8"));
const problems = [];
for (const [path, entry] of Object.entries(lock.packages ?? {})) {
  if (path === "" || entry.dev || entry.optional) continue;
  let installed = null;
  try {
    installed = JSON.parse(readFileSync(join(folder, path, "package.json"), "utf8")).version;
  } catch {
    problems.push(`${path.replace(/^node_modules\//, "")} is not installed`);
    continue;
  }
  if (installed !== entry.version) {
    problems.push(`${path.replace(/^node_modules\//, "")} is ${installed}, not ${entry.version}`);
  }
}
if (problems.length > 0) {
  console.log(problems.join("; "));
  process.exit(1);
}
