#!/usr/bin/env node
// Checks deploy/k8s (docs/deploy.md) without a cluster:
//   1. renders every kustomization (kustomization.yaml with resources, strategic-merge patches
//      and images: the part of kustomize these use; anything else is refused, not ignored),
//   2. validates every object against the Kubernetes schemas (kubernetes-models, pinned in
//      tests/deploy/package-lock.json) and checks what the schemas cannot: probes on /healthz and
//      /readyz, non-root with the image's uid (docker/Dockerfile), a read-only root filesystem
//      with every path the command writes on a volume, requests and limits, volumes and claims
//      that exist, and an Indexed Job whose completions are its --shard-count,
//   3. with --pitwall, runs the map build as the cluster would: each pod of the Indexed Job (its
//      container's args under the image's entrypoint, with the image's, the ConfigMap's and the
//      container's environment and JOB_COMPLETION_INDEX, its volumes as folders, all pods at
//      once), then the merge Job's command, on a tiny grid (--grid and --step-m replaced, all
//      else as written); the map it fits must be, file for file, the map of a single-process
//      `pitwall map build` of the same grid.
//
//   node tests/deploy/k8s.mjs [--pitwall build/release/cli/pitwall] [--keep] [--print DIR]
//
// --print DIR writes the rendered objects of deploy/k8s/DIR as YAML (to compare with
// `kubectl kustomize deploy/k8s/DIR` where kubectl is installed).
import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import YAML from "yaml";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const k8s = path.join(root, "deploy/k8s");
const args = process.argv.slice(2);
const option = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : undefined;
};
const failures = [];
const fail = (where, what) => failures.push(`${where}: ${what}`);

// ---- 1. Rendering --------------------------------------------------------------------------

const readYaml = (file) =>
  YAML.parseAllDocuments(fs.readFileSync(file, "utf8"))
    .map((d) => {
      if (d.errors.length) throw new Error(`${file}: ${d.errors[0].message}`);
      return d.toJS();
    })
    .filter((o) => o !== null);
const isObject = (v) => v !== null && typeof v === "object" && !Array.isArray(v);
const clone = (v) => JSON.parse(JSON.stringify(v));
const key = (o) => `${o.kind}/${o.metadata?.name}`;

// Lists merged item by item on `name` by a strategic-merge patch (the Kubernetes types' merge
// key for these); any other list is replaced, as kustomize does for lists without a merge key.
const mergedByName = new Set(["containers", "initContainers", "volumes", "env"]);
function strategicMerge(base, patch, field = "") {
  if (isObject(base) && isObject(patch)) {
    const out = { ...base };
    for (const [k, v] of Object.entries(patch)) {
      if (v === null) delete out[k];
      else out[k] = k in base ? strategicMerge(base[k], v, k) : clone(v);
    }
    return out;
  }
  if (Array.isArray(base) && Array.isArray(patch) && mergedByName.has(field)) {
    const out = base.map(clone);
    for (const item of patch) {
      const i = out.findIndex((b) => b.name === item.name);
      if (i >= 0) out[i] = strategicMerge(out[i], item);
      else out.push(clone(item));
    }
    return out;
  }
  return clone(patch);
}

function podSpecs(o) {
  if (o.kind === "Deployment" || o.kind === "Job") return [o.spec?.template?.spec ?? {}];
  return [];
}
const containersOf = (spec) => [...(spec.initContainers ?? []), ...(spec.containers ?? [])];
const imageName = (image) => image.replace(/@.*$/, "").replace(/:[^:/]*$/, "");

function render(dir) {
  const file = path.join(dir, "kustomization.yaml");
  const [k] = readYaml(file);
  const known = ["apiVersion", "kind", "resources", "patches", "images"];
  for (const field of Object.keys(k)) {
    if (!known.includes(field)) throw new Error(`${file}: ${field} is not rendered by this check`);
  }
  let objects = [];
  for (const r of k.resources ?? []) {
    const p = path.resolve(dir, r);
    objects.push(...(fs.statSync(p).isDirectory() ? render(p) : readYaml(p)));
  }
  for (const patch of k.patches ?? []) {
    if (patch.target || patch.patch || !patch.path)
      throw new Error(`${file}: only patches given by path (strategic merge) are rendered`);
    for (const doc of readYaml(path.resolve(dir, patch.path))) {
      const i = objects.findIndex((o) => key(o) === key(doc) && o.apiVersion === doc.apiVersion);
      if (i < 0) throw new Error(`${file}: patch ${patch.path} matches no object (${key(doc)})`);
      objects[i] = strategicMerge(objects[i], doc);
    }
  }
  for (const img of k.images ?? []) {
    for (const o of objects) {
      for (const spec of podSpecs(o)) {
        for (const c of containersOf(spec)) {
          if (imageName(c.image) !== img.name) continue;
          const tag = c.image.slice(imageName(c.image).length);
          const name = img.newName ?? img.name;
          c.image = img.digest ? `${name}@${img.digest}` : img.newTag ? `${name}:${img.newTag}` : name + tag;
        }
      }
    }
  }
  const seen = new Set();
  for (const o of objects) {
    if (seen.has(key(o))) throw new Error(`${file}: ${key(o)} is defined twice`);
    seen.add(key(o));
  }
  return objects;
}

// ---- The image (docker/Dockerfile's last stage) ---------------------------------------------

function image() {
  const text = fs.readFileSync(path.join(root, "docker/Dockerfile"), "utf8").replace(/\\\n/g, " ");
  const stages = text.split(/^FROM /m);
  const last = stages[stages.length - 1];
  const env = {};
  let entrypoint = [];
  let workdir = "/";
  let uid;
  for (const line of last.split("\n")) {
    const m = line.match(/^(\w+)\s+(.*)$/);
    if (!m) continue;
    const [, instruction, rest] = m;
    if (instruction === "ENV") {
      for (const [, name, value] of rest.matchAll(/(\w+)=(\S+)/g)) env[name] = value;
    } else if (instruction === "ENTRYPOINT") {
      entrypoint = JSON.parse(rest);
    } else if (instruction === "WORKDIR") {
      workdir = rest.trim();
    } else if (instruction === "USER") {
      uid = Number(rest.trim().split(":")[0]);
    }
  }
  if (!Number.isInteger(uid) || uid === 0) throw new Error("docker/Dockerfile: USER is not a numeric non-root uid");
  if (!entrypoint.length) throw new Error("docker/Dockerfile: no ENTRYPOINT");
  return { env, entrypoint, workdir, uid };
}

// ---- 2. Validation -------------------------------------------------------------------------

async function validateSchema(where, o) {
  const group = o.apiVersion === "v1" ? "v1" : o.apiVersion;
  let model;
  try {
    model = (await import(`kubernetes-models/${group}/${o.kind}`))[o.kind];
  } catch {
    return fail(where, `no Kubernetes schema for ${o.apiVersion} ${o.kind}`);
  }
  try {
    new model(o).validate();
  } catch (e) {
    fail(where, `not a valid ${o.apiVersion} ${o.kind}: ${e.message}`);
  }
}

// The container's environment as the kubelet gives it: the image's, then envFrom, then env, with
// $(VAR) references expanded ($$ is a literal $).
function environment(c, objects, img, extra = {}) {
  const env = { ...img.env };
  const configMap = (name) => objects.find((o) => o.kind === "ConfigMap" && o.metadata.name === name);
  for (const from of c.envFrom ?? []) {
    const cm = from.configMapRef && configMap(from.configMapRef.name);
    if (from.configMapRef && !cm && !from.configMapRef.optional)
      throw new Error(`envFrom names ConfigMap ${from.configMapRef.name}, which is not rendered`);
    Object.assign(env, cm?.data ?? {});
  }
  for (const e of c.env ?? []) {
    if ("value" in e) env[e.name] = expand(e.value, env);
    else if (e.valueFrom?.configMapKeyRef) {
      const ref = e.valueFrom.configMapKeyRef;
      const v = configMap(ref.name)?.data?.[ref.key];
      if (v === undefined && !ref.optional) throw new Error(`${e.name}: ConfigMap ${ref.name} has no ${ref.key}`);
      if (v !== undefined) env[e.name] = v;
    }
    // Secrets are not rendered; every one the manifests use is optional.
  }
  return { ...env, ...extra };
}
const expand = (text, env) =>
  String(text).replace(/\$\$|\$\(([A-Za-z_][A-Za-z0-9_]*)\)/g, (m, name) =>
    m === "$$" ? "$" : name in env ? env[name] : m,
  );

function commandOf(c, env, img) {
  return [...(c.command ?? img.entrypoint), ...(c.args ?? [])].map((a) =>
    expand(a, env),
  );
}
const flag = (argv, name) => {
  const i = argv.indexOf(name);
  return i >= 0 ? argv[i + 1] : undefined;
};
const under = (p, dir) => p === dir || p.startsWith(dir.endsWith("/") ? dir : dir + "/");

function checkWorkload(where, o, objects, claims, img) {
  for (const spec of podSpecs(o)) {
    const sc = spec.securityContext ?? {};
    if (sc.runAsNonRoot !== true) fail(where, "pod securityContext.runAsNonRoot is not true");
    if (sc.runAsUser !== img.uid)
      fail(where, `pod runs as uid ${sc.runAsUser}, the image's user is ${img.uid} (docker/Dockerfile)`);
    if (sc.fsGroup === undefined) fail(where, "pod has no fsGroup: its volumes may not be writable");
    const volumes = new Map((spec.volumes ?? []).map((v) => [v.name, v]));
    for (const v of volumes.values()) {
      if (v.persistentVolumeClaim && !claims.has(v.persistentVolumeClaim.claimName))
        fail(where, `volume ${v.name} claims ${v.persistentVolumeClaim.claimName}, which no manifest defines`);
    }
    for (const c of containersOf(spec)) {
      const at = `${where} container ${c.name}`;
      if (imageName(c.image).split("/").pop() !== "pitwall") fail(at, `image ${c.image} is not pitwall's`);
      const csc = c.securityContext ?? {};
      if (csc.readOnlyRootFilesystem !== true) fail(at, "readOnlyRootFilesystem is not true");
      if (csc.allowPrivilegeEscalation !== false) fail(at, "allowPrivilegeEscalation is not false");
      for (const kind of ["requests", "limits"]) {
        for (const r of ["cpu", "memory"]) {
          if (!c.resources?.[kind]?.[r]) fail(at, `no resources.${kind}.${r}`);
        }
      }
      for (const m of c.volumeMounts ?? []) {
        if (!volumes.has(m.name)) fail(at, `mounts volume ${m.name}, which the pod does not have`);
      }
      // What the command writes, each on a volume: the root filesystem is read-only.
      const env = environment(c, objects, img);
      const argv = commandOf(c, env, img);
      const writes = [["/tmp", "temporary files"], [env.PITWALL_CACHE_DIR, "PITWALL_CACHE_DIR"]];
      if (argv.includes("serve")) writes.push([path.posix.dirname(flag(argv, "--db") ?? ""), "--db's folder"]);
      for (const f of ["--out-dir", "--db"]) {
        if (!argv.includes("serve") && flag(argv, f)) writes.push([flag(argv, f), f]);
      }
      for (const [p, what] of writes) {
        if (!p || !p.startsWith("/")) fail(at, `${what} is not an absolute path (${p})`);
        else if (!(c.volumeMounts ?? []).some((m) => under(p, m.mountPath) && !m.readOnly))
          fail(at, `${what} ${p} is on no writable volume (the root filesystem is read-only)`);
      }
    }
  }
}

function checkService(where, o, objects) {
  const spec = o.spec.template.spec;
  const c = spec.containers.find((x) => (x.args ?? []).includes("serve"));
  if (!c) return fail(where, "no container runs `pitwall serve`");
  if (o.spec.replicas !== 1) fail(where, "replicas is not 1 (one SQLite writer)");
  if (o.spec.strategy?.type !== "Recreate") fail(where, "strategy is not Recreate (a ReadWriteOnce database)");
  const port = Number(flag(c.args, "--port"));
  const named = (c.ports ?? []).find((p) => p.containerPort === port);
  if (!named) fail(where, `no container port ${port} (serve --port)`);
  const probe = (p, want) => {
    if (p?.httpGet?.path !== want) return fail(where, `${want} probe missing (has ${p?.httpGet?.path})`);
    const pp = p.httpGet.port;
    if (pp !== port && pp !== named?.name) fail(where, `${want} probe on port ${pp}, serve listens on ${port}`);
  };
  probe(c.livenessProbe, "/healthz");
  probe(c.readinessProbe, "/readyz");
  const labels = o.spec.template.metadata?.labels ?? {};
  const selected = Object.entries(o.spec.selector?.matchLabels ?? {}).every(([k, v]) => labels[k] === v);
  if (!selected) fail(where, "selector does not select the pod template's labels");
  const services = objects.filter((s) => s.kind === "Service");
  if (!services.length) fail(where, "no Service");
  for (const s of services) {
    const sel = Object.entries(s.spec.selector ?? {}).every(([k, v]) => labels[k] === v);
    if (!sel) fail(key(s), "selector does not select the pitwall pod");
    for (const p of s.spec.ports) {
      if (p.targetPort !== port && p.targetPort !== named?.name) fail(key(s), `targetPort ${p.targetPort} is not serve's`);
    }
  }
}

function shardJobs(objects) {
  return objects.filter((o) => o.kind === "Job" && o.spec.completionMode === "Indexed");
}
function checkMapBuild(where, objects) {
  const shards = shardJobs(objects);
  const merges = objects.filter((o) => o.kind === "Job" && o.spec.template.spec.containers.some((c) => (c.args ?? []).slice(0, 2).join(" ") === "map merge"));
  if (shards.length !== 1) return fail(where, `${shards.length} Indexed Jobs, not one`);
  if (merges.length !== 1) return fail(where, `${merges.length} merge Jobs, not one`);
  const job = shards[0];
  const c = job.spec.template.spec.containers[0];
  const count = Number(flag(c.args, "--shard-count"));
  if ((c.args ?? []).slice(0, 2).join(" ") !== "map build") fail(key(job), "does not run `pitwall map build`");
  if (c.args.includes("--shard")) fail(key(job), "names --shard: the shard is the pod's JOB_COMPLETION_INDEX");
  if (!c.args.includes("--no-fit")) fail(key(job), "fits in a shard (--no-fit missing)");
  if (job.spec.completions !== count)
    fail(key(job), `completions ${job.spec.completions} but --shard-count ${flag(c.args, "--shard-count")}`);
  if (!(job.spec.parallelism >= 1 && job.spec.parallelism <= job.spec.completions))
    fail(key(job), `parallelism ${job.spec.parallelism} outside 1..completions`);
  for (const j of [job, merges[0]]) {
    if (j.spec.template.spec.restartPolicy !== "Never") fail(key(j), "restartPolicy is not Never (podFailurePolicy needs it)");
  }
  if (merges[0].spec.suspend !== true) fail(key(merges[0]), "is not created suspended (it would merge before the shards are done)");
  return { job, merge: merges[0] };
}

// ---- 3. The map build, run as the cluster runs it ------------------------------------------

function run(argv, env, cwd, label, log) {
  return new Promise((resolve) => {
    const started = Date.now();
    const child = spawn(argv[0], argv.slice(1), { env, cwd, stdio: ["ignore", "pipe", "pipe"] });
    let out = "";
    child.stdout.on("data", (d) => (out += d));
    child.stderr.on("data", (d) => (out += d));
    child.on("close", (code) => {
      log.push(`$ ${label}: ${argv.join(" ")}  [exit ${code}, ${((Date.now() - started) / 1000).toFixed(1)} s]\n${out}`);
      resolve(code);
    });
  });
}

const tinyGrid = {
  name: "deploy-test",
  description: "four lines of the default car at Bahrain: one shard each",
  nominal: { fuel_mj: [{ from: 74, to: 88, count: 8 }], battery_delta_mj: [-1, 0, 1], mass_kg: [800] },
  battery: { fuel_mj: [80], battery_delta_mj: [1], mass_kg: [800], battery_init_mj: [1, 3.5] },
};

function setFlag(argv, name, value) {
  const out = [...argv];
  const i = out.indexOf(name);
  if (i >= 0) out[i + 1] = value;
  else out.push(name, value);
  return out;
}

// A pod's command on this machine: its volumes as folders of `sandbox` (a claim's shared by
// every pod, an emptyDir its own), paths under a mount moved there, the image's entrypoint the
// binary under test, the image's WORKDIR an empty folder that must stay empty (read-only root).
function localPod(pod, c, objects, img, sandbox, pitwall, extraEnv) {
  const spec = pod.spec.template.spec;
  const mounts = (c.volumeMounts ?? []).map((m) => {
    const v = spec.volumes.find((x) => x.name === m.name);
    const dir = v.persistentVolumeClaim
      ? path.join(sandbox, "claims", v.persistentVolumeClaim.claimName)
      : path.join(sandbox, "pods", extraEnv.POD, m.name);
    fs.mkdirSync(dir, { recursive: true });
    return { at: m.mountPath, dir };
  });
  mounts.sort((a, b) => b.at.length - a.at.length);
  const local = (p) => {
    for (const m of mounts) if (under(p, m.at)) return m.dir + p.slice(m.at.length);
    return p;
  };
  const env = environment(c, objects, img, extraEnv);
  delete env.POD;
  const argv = commandOf(c, env, img).map(local);
  if (argv[0] !== "pitwall") throw new Error(`${key(pod)}: the command is ${argv[0]}, not the image's pitwall`);
  argv[0] = pitwall;
  const localEnv = Object.fromEntries(Object.entries(env).map(([k, v]) => [k, local(v)]));
  const cwd = path.join(sandbox, "pods", extraEnv.POD, "rootfs", img.workdir);
  fs.mkdirSync(cwd, { recursive: true });
  return { argv, env: { PATH: process.env.PATH, ...localEnv }, cwd };
}

async function simulate(objects, img, pitwall, keep) {
  const { job, merge } = checkMapBuild("map-build", objects) ?? {};
  if (!job) return;
  const sandbox = fs.mkdtempSync(path.join(os.tmpdir(), "pitwall-k8s-"));
  const log = [];
  const grid = path.join(sandbox, "grid.json");
  fs.writeFileSync(grid, JSON.stringify(tinyGrid));
  const tiny = (argv) => setFlag(setFlag(argv, "--grid", grid), "--step-m", "50");
  const started = Date.now();
  try {
    const c = job.spec.template.spec.containers[0];
    const pods = [];
    for (let i = 0; i < job.spec.completions; ++i) {
      const p = localPod(job, c, objects, img, sandbox, pitwall, { JOB_COMPLETION_INDEX: String(i), POD: `shard-${i}` });
      p.argv = tiny(p.argv);
      pods.push(p);
    }
    // parallelism pods at a time, as the Job controller runs them.
    const codes = [];
    for (let i = 0; i < pods.length; i += job.spec.parallelism) {
      const batch = pods.slice(i, i + job.spec.parallelism);
      codes.push(...(await Promise.all(batch.map((p, j) => run(p.argv, p.env, p.cwd, `${key(job)} index ${i + j}`, log)))));
    }
    codes.forEach((code, i) => code !== 0 && fail(key(job), `pod ${i} exited ${code}`));
    const cacheDir = pods[0].env.PITWALL_CACHE_DIR;
    const shardFiles = fs.readdirSync(path.join(cacheDir, "builds")).filter((f) => /\.shard-\d+-of-\d+\.db$/.test(f));
    if (shardFiles.length !== job.spec.completions)
      fail(key(job), `${shardFiles.length} shard databases written, not ${job.spec.completions}`);

    const mc = merge.spec.template.spec.containers[0];
    const m = localPod(merge, mc, objects, img, sandbox, pitwall, { POD: "merge" });
    if ((await run(m.argv, m.env, m.cwd, key(merge), log)) !== 0) fail(key(merge), "the merge failed");
    const merged = m.argv[m.argv.indexOf("--out-dir") + 1];

    // The same build in one process: the shard pod's command without its shard, on its own cache.
    const single = { ...pods[0], env: { ...pods[0].env, PITWALL_CACHE_DIR: path.join(sandbox, "single") } };
    delete single.env.JOB_COMPLETION_INDEX;
    single.argv = pods[0].argv.filter((a, i, all) => a !== "--no-fit" && a !== "--shard-count" && all[i - 1] !== "--shard-count");
    if ((await run(single.argv, single.env, single.cwd, "single-process build", log)) !== 0) fail("single-process build", "failed");
    const wholeDir = path.join(sandbox, "single", "maps");
    const names = (d) => (fs.existsSync(d) ? fs.readdirSync(d).sort() : []);
    const want = names(wholeDir);
    if (want.length !== 2) fail("single-process build", `wrote ${want.join(", ") || "no map"}`);
    if (names(merged).join() !== want.join()) fail(key(merge), `wrote ${names(merged).join(", ") || "no map"}, the single build ${want.join(", ")}`);
    for (const f of want) {
      const a = path.join(wholeDir, f);
      const b = path.join(merged, f);
      if (fs.existsSync(b) && !fs.readFileSync(a).equals(fs.readFileSync(b)))
        fail(key(merge), `${f} differs from the single-process build's`);
    }
    for (const p of [...pods, m]) {
      const left = fs.readdirSync(p.cwd);
      if (left.length) fail("read-only root", `${p.cwd} (the image's WORKDIR) was written: ${left.join(", ")}`);
    }
    console.log(
      `k8s: map build of ${job.spec.completions} shards (tiny grid) + merge + single build in ${((Date.now() - started) / 1000).toFixed(1)} s; merged map ${want.filter((f) => f.endsWith(".json")).join("")} ${failures.length ? "FAILED" : "equals the single-process build's"}`,
    );
  } finally {
    if (failures.length || args.includes("-v")) console.log(log.join("\n"));
    if (keep) console.log(`k8s: kept ${sandbox}`);
    else fs.rmSync(sandbox, { recursive: true, force: true });
  }
}

// ---- main -----------------------------------------------------------------------------------

const kustomizations = [];
(function find(dir) {
  if (fs.existsSync(path.join(dir, "kustomization.yaml"))) kustomizations.push(path.relative(k8s, dir));
  for (const e of fs.readdirSync(dir, { withFileTypes: true })) if (e.isDirectory()) find(path.join(dir, e.name));
})(k8s);

if (option("--print")) {
  const objects = render(path.join(k8s, option("--print")));
  process.stdout.write(objects.map((o) => YAML.stringify(o)).join("---\n"));
  process.exit(0);
}

const img = image();
const rendered = new Map();
for (const k of kustomizations) {
  try {
    rendered.set(k, render(path.join(k8s, k)));
  } catch (e) {
    fail(k, e.message);
  }
}
// Claims: those of the kustomization itself, and the service's (the map build uses its volumes).
const serviceClaims = (rendered.get("base") ?? []).filter((o) => o.kind === "PersistentVolumeClaim");
let count = 0;
for (const [k, objects] of rendered) {
  const claims = new Set([...objects, ...serviceClaims].filter((o) => o.kind === "PersistentVolumeClaim").map((o) => o.metadata.name));
  for (const o of objects) {
    const where = `${k}: ${key(o)}`;
    ++count;
    await validateSchema(where, o);
    try {
      checkWorkload(where, o, objects, claims, img);
      if (o.kind === "Deployment") checkService(where, o, objects);
    } catch (e) {
      fail(where, e.message);
    }
  }
  if (shardJobs(objects).length) checkMapBuild(k, objects);
  if (!objects.some((o) => o.kind === "Deployment" || o.kind === "Job")) fail(k, "renders no Deployment or Job");
}
console.log(`k8s: ${rendered.size} kustomizations (${kustomizations.join(", ")}), ${count} objects rendered and validated`);
if (option("--pitwall") && rendered.has("map-build")) {
  await simulate(rendered.get("map-build"), img, path.resolve(option("--pitwall")), args.includes("--keep"));
} else if (option("--pitwall")) {
  fail("map-build", "no deploy/k8s/map-build kustomization to run");
}
for (const f of failures) console.error(`FAIL ${f}`);
console.log(failures.length ? `k8s: ${failures.length} problems` : "k8s: ok");
process.exit(failures.length ? 1 : 0);
