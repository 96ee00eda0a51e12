// Browser tests of `drillstab serve` in headless Debian chromium (playwright-core, no browser
// download). Run by ../ci.sh; usage: node test.mjs DRILLSTAB_BINARY [--screenshot PATH]
//
// 1. The WOB control is moved across the example rig's stick-slip boundary: the page's
//    stick-slip verdict flips between the two slider steps (0.1 kN) around the WOB where
//    `drillstab critical --config examples/rgd_oil_well.toml --vary psi --mode torsional`
//    puts the first torsional crossing (converted to WOB by `drillstab convert --json`:
//    W = W_f + (W0 - W_f) Psi/Psi0, the linear map of ERRATA §7).
// 2. Fifty rapid slider moves: the panel ends showing the verdict of the last position only.
// 3. A rig file with an error shows the CLI's message (`drillstab map --config FILE`).
// 4. The top-drive control: with the soft-torque controller the stick-slip verdict flips where
//    `drillstab critical --config examples/rgd_top_drive.toml` puts its first crossing (a scan
//    of the root count of the controlled characteristic), the map draws the onset line, and a
//    weight unstable with the rigid top is stable with the soft one.
// 5. The map draws its torsional boundary; the nonlinear envelope on demand shows the CLI's
//    classes (`drillstab map --nonlinear`); the simulation panel draws both series and the
//    stick intervals of a stick-slip point.
import { chromium } from "playwright-core";
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, writeFileSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, dirname, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const bin = resolve(process.argv[2]);
const shotArg = process.argv.indexOf("--screenshot");
const screenshot = shotArg > 0 ? resolve(process.argv[shotArg + 1]) : null;
const root = resolve(dirname(fileURLToPath(import.meta.url)), "../../..");
const example = join(root, "examples/rgd_oil_well.toml");
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}

// the independent number: the CLI's first torsional crossing, in kN
const crit = JSON.parse(execFileSync(bin, ["critical", "--config", example, "--vary", "psi", "--from", "0", "--to", "20", "--mode", "torsional", "--json"]));
const conv = JSON.parse(execFileSync(bin, ["convert", "--config", example, "--json"]));
const crossings = crit.crossings || crit.transitions;
const first = crossings.find((c) => c.direction === "destabilizing");
const psiC = first.value;
const psi0 = conv.dimensionless.psi;
const w0 = conv.steady_state.weight_on_bit_n / 1e3, wf = conv.steady_state.friction_weight_n / 1e3;
const wobC = wf + (w0 - wf) * psiC / psi0;
console.log(`critical (CLI): Psi = ${psiC}, WOB = ${wobC.toFixed(4)} kN`);

// start `drillstab serve ARGS`; resolves to [url, everything printed on stderr up to it]
function start(args) {
  const proc = spawn(bin, ["serve", "--port", "0", ...args], { stdio: ["ignore", "ignore", "pipe"] });
  return [proc, new Promise((ok, fail) => {
    let text = "";
    proc.stderr.on("data", (d) => { text += d; const m = text.match(/http:\/\/[^ ]+\//); if (m) ok([m[0], text]); });
    proc.on("exit", (c) => fail(new Error(`server exited ${c}: ${text}`)));
    setTimeout(() => fail(new Error("server did not start: " + text)), 20000);
  })];
}
{
  const [open, started] = start(["--bind", "0.0.0.0"]);
  const [, text] = await started;
  open.kill();
  check(/^warning: listening on 0\.0\.0\.0:\d+, reachable from the network/.test(text), "--bind 0.0.0.0 warns on stderr");
}
const [server, started] = start([]);
const [url, banner] = await started;
check(!banner.includes("warning") && url.startsWith("http://127.0.0.1:"), `default bind is loopback (${url})`);
const profile = mkdtempSync(join(tmpdir(), "drillstab-chromium-"));
const browser = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  viewport: { width: 1150, height: 1000 },
});
try {
  const page = browser.pages()[0] || await browser.newPage();
  page.setDefaultTimeout(60000);
  await page.goto(url);
  const ready = async (wob) => {
    await page.waitForFunction((w) => {
      const p = document.getElementById("point-panel");
      return p.dataset.state === "ready" && Number(p.dataset.wob) === w;
    }, wob);
    return page.textContent("#stickslip");
  };
  // move the slider as a user does: value + input event
  const slide = (wob) => page.evaluate((w) => {
    const s = document.getElementById("wob-slider");
    s.value = String(w);
    s.dispatchEvent(new Event("input", { bubbles: true }));
  }, wob);

  await ready(60);
  check((await page.textContent("#stickslip")) === "stable", "stick-slip stable at the file's 60 kN");
  const below = Math.floor(wobC * 10) / 10, above = Math.round((below + 0.1) * 10) / 10;
  const verdicts = [];
  for (const w of [below - 5, below, above, above + 5]) {
    await slide(w);
    verdicts.push([w, await ready(w)]);
  }
  console.log("  slider → verdict:", verdicts.map(([w, v]) => `${w.toFixed(1)} kN ${v}`).join(", "));
  check(verdicts[0][1] === "stable" && verdicts[1][1] === "stable", `stable below ${below} kN`);
  check(verdicts[2][1] === "unstable" && verdicts[3][1] === "unstable", `unstable from ${above} kN (CLI: ${wobC.toFixed(3)} kN)`);

  // rapid moves: only the last position's verdict ends on screen
  for (let k = 0; k < 50; k++) await slide(60 + k);
  const last = await ready(109);
  check(last === (109 < wobC ? "stable" : "unstable") && Number(await page.getAttribute("#point-panel", "data-wob")) === 109, "after 50 rapid moves the panel shows 109 kN");
  const fresh = Number(await page.inputValue("#wob"));
  check(fresh === 109, "the WOB field agrees with the shown answer");

  // an ROP typed in: the page continues by the weight on bit it implies; at fixed RPM the
  // cutting weight is proportional to the ROP (ERRATA §7): W = W_f + (W0 - W_f) ROP/ROP0,
  // ROP0 the file's feed velocity (convert --json)
  {
    await slide(60);
    await ready(60);
    const rop0 = conv.physical.feed_velocity_m_per_s * 3600;
    const want = wf + (w0 - wf) * 2;
    await page.fill("#rop", (2 * rop0).toFixed(4));
    await page.dispatchEvent("#rop", "change");
    await page.waitForFunction((w) => Math.abs(Number(document.getElementById("point-panel").dataset.wob) - w) < 0.01, want);
    const shown = Number(await page.inputValue("#wob"));
    check(Math.abs(shown - want) < 0.01, `ROP ${(2 * rop0).toFixed(2)} m/h: WOB ${shown} kN (ERRATA §7: ${want.toFixed(3)} kN)`);
  }

  // the map: torsional boundary curve drawn
  await page.waitForFunction(() => document.getElementById("map").dataset.state === "ready");
  const curves = await page.$$eval("polyline.curve[data-mode=torsional]", (l) => l.map((p) => p.getAttribute("points").split(" ").length));
  check(curves.length > 0 && Math.max(...curves) > 10, `map: ${curves.length} torsional curve(s) drawn`);

  // the nonlinear envelope on demand: the page's classes are the CLI's (`map --nonlinear`)
  {
    const dir = mkdtempSync(join(tmpdir(), "drillstab-env-"));
    execFileSync(bin, ["map", "--config", example, "--nonlinear", "--cells", "6x4", "--rpm", "20:200", "--wob", "0:150kN", "--json", join(dir, "env.json"), "--quiet"], { stdio: ["ignore", "ignore", "pipe"] });
    const want = JSON.parse(readFileSync(join(dir, "env.json"), "utf8")).counts;
    rmSync(dir, { recursive: true, force: true });
    await page.fill("#envelope-cells", "6x4");
    await page.click("#envelope-run");
    await page.waitForFunction(() => document.getElementById("envelope-status").dataset.state === "ready");
    const tiles = await page.$$eval("rect.env-tile", (l) => l.map((r) => r.dataset.class));
    const got = {};
    for (const c of tiles) got[c] = (got[c] || 0) + 1;
    const same = Object.keys(want).every((k) => k === "stable" || (got[k] || 0) === want[k]);
    check(tiles.length > 0 && same, `envelope 6x4: page ${JSON.stringify(got)} vs CLI ${JSON.stringify(want)}`);
  }

  // the simulation panel at a stick-slip point
  await slide(120);
  await ready(120);
  await page.click("#simulate");
  await page.waitForFunction(() => document.getElementById("sim-panel").dataset.state === "ready"
    && /120 kN/.test(document.getElementById("sim-status").textContent));
  const series = await page.$$eval("#sim-panel polyline.series", (l) => l.map((p) => p.getAttribute("points").split(" ").length));
  const sticks = await page.$$eval("#plot-speed rect.stick", (l) => l.length);
  check(series.length === 2 && Math.min(...series) > 100, `simulation: two series of ${series.join(", ")} points`);
  check(sticks > 0, `simulation at 120 kN: ${sticks} stick intervals shaded`);
  // the top-drive controller: the soft-torque verdict flips at the CLI's crossing
  {
    const soft = join(root, "examples/rgd_top_drive.toml");
    const c = JSON.parse(execFileSync(bin, ["critical", "--config", soft, "--vary", "psi", "--from", "0", "--to", "20", "--json"]));
    const psiS = c.critical[0].value;
    const wobS = wf + (w0 - wf) * psiS / psi0;
    console.log(`soft torque critical (CLI): Psi = ${psiS}, WOB = ${wobS.toFixed(4)} kN`);
    await page.fill("#wob-hi", "200");
    await page.dispatchEvent("#wob-hi", "change");
    await page.selectOption("#td-controller", "soft_torque");
    await page.waitForFunction(() => document.getElementById("map").dataset.controller === "soft_torque" && document.getElementById("map").dataset.state === "ready");
    const line = await page.$$eval("polyline.td-onset", (l) => l.map((p) => p.getAttribute("points").split(" ").length));
    check(line.length > 0 && Math.max(...line) > 20, `map: the soft-torque onset line drawn (${line.join(", ")} points)`);
    const softReady = async (wob) => {
      await page.waitForFunction((w) => {
        const p = document.getElementById("point-panel");
        return p.dataset.state === "ready" && Number(p.dataset.wob) === w && p.dataset.controller === "soft_torque";
      }, wob);
      return page.textContent("#stickslip");
    };
    const b = Math.floor(wobS * 10) / 10, a = Math.round((b + 0.1) * 10) / 10;
    const seen = [];
    for (const w of [Math.round(wobC) + 5, b, a]) {
      await slide(w);
      seen.push([w, await softReady(w)]);
    }
    console.log("  soft torque, slider → verdict:", seen.map(([w, v]) => `${w.toFixed(1)} kN ${v}`).join(", "));
    check(seen[0][1] === "stable", `soft torque: stable at ${seen[0][0]} kN, where the rigid top is unstable (rigid onset ${wobC.toFixed(2)} kN)`);
    check(seen[1][1] === "stable" && seen[2][1] === "unstable", `soft torque: flips between ${b} and ${a} kN (CLI: ${wobS.toFixed(3)} kN)`);
    if (screenshot) {
      // the page with the soft-torque onset over the rigid map and a simulated point
      await slide(100);
      await softReady(100);
      await page.click("#simulate");
      await page.waitForFunction(() => /100 kN/.test(document.getElementById("sim-status").textContent));
      await page.screenshot({ path: screenshot, fullPage: false });
      console.log("screenshot:", screenshot);
    }
    await page.selectOption("#td-controller", "rigid");
    await page.fill("#wob-hi", "150");
    await page.dispatchEvent("#wob-hi", "change");
    await page.waitForFunction(() => document.getElementById("map").dataset.controller === "rigid" && document.getElementById("map").dataset.state === "ready");
  }

  // a rig file with an error: the CLI's message
  const dir = mkdtempSync(join(tmpdir(), "drillstab-rig-"));
  const bad = readFileSync(example, "utf8").replace("inner_diameter_m = 0.1086", "inner_diameter_m = 0.13");
  writeFileSync(join(dir, "bad_rig.toml"), bad);
  let cli = "";
  try { execFileSync(bin, ["map", "--config", "bad_rig.toml"], { cwd: dir, stdio: ["ignore", "ignore", "pipe"] }); }
  catch (e) { cli = e.stderr.toString().trim().replace(/^error: /, ""); }
  await page.setInputFiles("#file", join(dir, "bad_rig.toml"));
  await page.waitForFunction(() => document.getElementById("file-error").textContent.length > 0);
  const shown = await page.textContent("#file-error");
  check(cli.length > 0 && shown === cli, `rig file error: page "${shown}" vs CLI "${cli}"`);
  const marked = await page.$$eval("input.bad", (l) => l.map((i) => i.dataset.key));
  check(marked.includes("pipe.inner_diameter_m"), "the offending field is marked");
  rmSync(dir, { recursive: true, force: true });
} finally {
  await browser.close();
  server.kill();
  rmSync(profile, { recursive: true, force: true });
}
console.log(failures ? `${failures} browser check(s) failed` : "all browser checks passed");
process.exit(failures ? 1 : 0);
