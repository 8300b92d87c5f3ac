#!/usr/bin/env python3
"""Structure check of tools/cluster/gapf-indexed-job.yaml (there is no Kubernetes cluster here:
the manifest is parsed and its fields checked, never applied). Exit 1 naming the field."""
import sys

try:
    import yaml
except ImportError:
    print("FAILED: python3-yaml is not installed (tools/setup/install-deps.sh --tests installs it)")
    sys.exit(1)


def fail(msg):
    print("FAILED: " + sys.argv[1] + ": " + msg)
    sys.exit(1)


docs = [d for d in yaml.safe_load_all(open(sys.argv[1])) if d is not None]
if len(docs) != 1:
    fail("expected one document, got %d" % len(docs))
job = docs[0]
if job.get("apiVersion") != "batch/v1" or job.get("kind") != "Job":
    fail("apiVersion/kind must be batch/v1 Job")
spec = job.get("spec", {})
if spec.get("completionMode") != "Indexed":
    fail("spec.completionMode must be Indexed (JOB_COMPLETION_INDEX is set only then)")
completions = spec.get("completions")
if not isinstance(completions, int) or completions < 1:
    fail("spec.completions must be a positive integer")
if not isinstance(spec.get("parallelism"), int) or not 1 <= spec["parallelism"] <= completions:
    fail("spec.parallelism must be in 1..completions")
pod = spec.get("template", {}).get("spec", {})
if pod.get("restartPolicy") not in ("Never", "OnFailure"):
    fail("spec.template.spec.restartPolicy must be Never or OnFailure for a Job")
containers = pod.get("containers") or []
if len(containers) != 1:
    fail("expected one container")
c = containers[0]
env = {e["name"]: e.get("value") for e in c.get("env", [])}
if env.get("GAPF_SHARDS") != str(completions):
    fail("env GAPF_SHARDS (%r) must equal spec.completions (%d)" % (env.get("GAPF_SHARDS"), completions))
cmd = " ".join(c.get("command", []) + c.get("args", []))
for needed in ("gapf run", "--shard", "JOB_COMPLETION_INDEX + 1", "${GAPF_SHARDS}", "--out", "--input"):
    if needed not in cmd:
        fail("the container command lacks '%s': %s" % (needed, cmd))
mounts = {m["name"]: m["mountPath"] for m in c.get("volumeMounts", [])}
volumes = {v["name"]: v for v in pod.get("volumes", [])}
for name, path in mounts.items():
    if name not in volumes:
        fail("volumeMount %s has no volume" % name)
if not any(p == "/data" for p in mounts.values()) or "/data/out" not in cmd:
    fail("the output tree (/data/out) must be on the shared volume mounted at /data")
print("PASSED: %s: Indexed Job, %d completions, --shard from JOB_COMPLETION_INDEX, outputs on a shared volume" % (sys.argv[1], completions))
