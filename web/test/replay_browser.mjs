// Drives the replay viewer in Debian's Chromium (headless, through playwright-core): loads
// replay.html from file://, fails on any console error, picks a trial (and a second policy beside
// it), moves the time slider, and checks by pixels that the robot is drawn where the MCAP log of
// the same trial says it is at that time, and that the camera and grid panels are not blank.
// Saves a screenshot.
//
//   node web/test/replay_browser.mjs --html R.html --mcap TRIAL.mcap --trial P,GESTURE,POLICY[,POLICY_B]
//        --at FRACTION --screenshot OUT.png
// Exits 1 with a message when a check fails.
import { chromium } from "playwright-core";
import { openIndexed } from "./check_mcap.mjs";
import { readFile } from "node:fs/promises";
import { resolve } from "node:path";

const args = Object.fromEntries(process.argv.slice(2).reduce((a, v, i, all) => (v.startsWith("--") ? [...a, [v.slice(2), all[i + 1]]] : a), []));
for (const k of ["html", "mcap", "trial", "screenshot"]) if (!args[k]) { console.error(`missing --${k}`); process.exit(2); }
const [participant, gesture, policyA, policyB = ""] = args.trial.split(",");
const fraction = Number(args.at ?? 0.5);

// the robot's track from the MCAP log: (t, x, y, yaw) of map -> base_link
async function trackFromMcap(path) {
  const bytes = new Uint8Array(await readFile(path));
  const reader = await openIndexed(bytes);
  const track = [];
  for await (const m of reader.readMessages({ topics: ["/tf"] })) {
    const base = JSON.parse(new TextDecoder().decode(m.data)).transforms.find((t) => t.child_frame_id === "base_link");
    const q = base.rotation;
    track.push({ t: Number(m.logTime) / 1e9, x: base.translation.x, y: base.translation.y, yaw: 2 * Math.atan2(q.z, q.w) });
  }
  return track;
}

function check(ok, msg) { if (!ok) { console.error(`replay_browser: FAIL: ${msg}`); process.exit(1); } }

const track = await trackFromMcap(args.mcap);
check(track.length > 10, `the MCAP log has ${track.length} /tf messages`);
const browser = await chromium.launch({ executablePath: process.env.G2P_CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox"] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) errors.push(`network request ${r.url()}`); });
  await page.goto("file://" + resolve(args.html));
  await page.waitForFunction(() => window.g2pReplay !== undefined, null, { timeout: 10000 });
  await page.evaluate(([p, g, a, b]) => window.g2pReplay.select(Number(p), g, a, b), [participant, gesture, policyA, policyB]);
  // move the slider as a user would (the input event), then read the time it stands for
  await page.locator("#slider").fill(String(Math.round(fraction * 1000)));
  const t = await page.evaluate(() => (Number(document.getElementById("slider").value) / 1000) * window.g2pReplay.duration());
  await page.waitForTimeout(300);  // the PNG frames decode asynchronously
  await page.evaluate(() => window.g2pReplay.render());
  check(errors.length === 0, `console errors: ${errors.join(" | ")}`);

  // where the log says the robot is at t (its last sample at or before t), in canvas pixels
  let pose = track[0];
  for (const s of track) if (s.t <= t + 1e-6) pose = s;
  const probe = await page.evaluate(({ x, y, yaw }) => {
    const c = document.querySelector("#pane0 .topdown"), v = JSON.parse(c.dataset.view), ctx = c.getContext("2d");
    // 0.1 m behind base_link and 0.1 m to its left: inside the footprint, off the heading line
    const px = x - 0.1 * Math.cos(yaw) - 0.1 * Math.sin(yaw), py = y - 0.1 * Math.sin(yaw) + 0.1 * Math.cos(yaw);
    const cx = Math.round(v.ox + v.s * px), cy = Math.round(v.oy - v.s * py);
    const far = ctx.getImageData(Math.round(v.ox + v.s * (x + 3)), cy, 1, 1).data;  // 3 m away
    return { cx, cy, rgb: Array.from(ctx.getImageData(cx, cy, 1, 1).data.slice(0, 3)), far: Array.from(far.slice(0, 3)) };
  }, pose);
  const robotBlue = ([r, g, b]) => Math.abs(r - 30) < 40 && Math.abs(g - 90) < 40 && b > 180;
  check(robotBlue(probe.rgb), `at t=${t.toFixed(2)} s the log puts the robot at (${pose.x.toFixed(2)}, ${pose.y.toFixed(2)}): canvas pixel (${probe.cx}, ${probe.cy}) is rgb(${probe.rgb}), not the robot's blue`);
  const panels = await page.evaluate(() => ["#pane0 .camera", "#pane0 .grid"].map((sel) => {
    const c = document.querySelector(sel), d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sq = 0, n = 0;
    for (let i = 0; i < d.length; i += 4) { const g = (d[i] + d[i + 1] + d[i + 2]) / 3; sum += g; sq += g * g; ++n; }
    const mean = sum / n; return { sel, std: Math.sqrt(sq / n - mean * mean) };
  }));
  for (const p of panels) check(p.std > 5, `${p.sel} is blank (pixel std ${p.std.toFixed(1)})`);
  if (policyB) check(await page.locator("#pane1 .topdown").count() === 1, "the second policy's pane is missing");
  await page.screenshot({ path: args.screenshot, fullPage: true });
  console.log(JSON.stringify({ ok: true, t, robot: [pose.x, pose.y], pixel: [probe.cx, probe.cy], rgb: probe.rgb, panels, screenshot: args.screenshot }));
} finally {
  await browser.close();
}
