// node k8s_manifests_valid.cjs ROOT: the manifests of ROOT/deploy/k8s and the models ConfigMap that
// ROOT/deploy/k8s/models-configmap.py writes, each valid against the Kubernetes API's schemas
// (kubernetes-models, Kubernetes 1.27), and holding to what striderd needs of them: probes on its
// health endpoints, a grace period past its drain, a read-only root and a non-root user, the models
// where --models looks, and selectors that find the Deployment's pods.
const assert = require('node:assert/strict');
const { execFileSync } = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');
const YAML = require('yaml');
const { Deployment } = require('kubernetes-models/apps/v1');
const { ConfigMap, Service } = require('kubernetes-models/v1');
const { PodDisruptionBudget } = require('kubernetes-models/policy/v1');
const { HorizontalPodAutoscaler } = require('kubernetes-models/autoscaling/v2');

const root = process.argv[2];
const k8s = path.join(root, 'deploy', 'k8s');
const kinds = {
  'apps/v1 Deployment': Deployment,
  'v1 Service': Service,
  'v1 ConfigMap': ConfigMap,
  'policy/v1 PodDisruptionBudget': PodDisruptionBudget,
  'autoscaling/v2 HorizontalPodAutoscaler': HorizontalPodAutoscaler,
};

function check(condition, message) {
  assert.ok(condition, message);
  console.log(`ok: ${message}`);
}

// The object as its kind's model, validated; throws naming the first field at fault.
function validated(object, source) {
  const Model = kinds[`${object.apiVersion} ${object.kind}`];
  assert.ok(Model, `${source}: no schema for ${object.apiVersion} ${object.kind}`);
  const model = new Model(object);
  model.validate();
  return model;
}

const objects = {};
for (const file of fs.readdirSync(k8s).filter((name) => name.endsWith('.yaml')).sort()) {
  for (const document of YAML.parseAllDocuments(fs.readFileSync(path.join(k8s, file), 'utf8'))) {
    assert.equal(document.errors.length, 0, `${file}: ${document.errors.join('; ')}`);
    const object = document.toJS();
    validated(object, file);
    objects[object.kind] = object;
    check(true, `${file}: ${object.kind} ${object.metadata.name} is valid`);
  }
}
const configMap = JSON.parse(execFileSync('/usr/bin/python3', [path.join(k8s, 'models-configmap.py'), path.join(root, 'models')]));
validated(configMap, 'models-configmap.py');
check(true, `models-configmap.py models: ConfigMap ${configMap.metadata.name} is valid`);

// The validator is not blind: a port given as text fails.
const broken = structuredClone(objects.Deployment);
broken.spec.template.spec.containers[0].ports[0].containerPort = '7600';
assert.throws(() => validated(broken, 'a broken copy'), /containerPort/);
check(true, 'a Deployment with a port given as text is refused');

const deployment = objects.Deployment;
const pod = deployment.spec.template.spec;
const container = pod.containers.find((candidate) => candidate.name === 'striderd');
const option = (name) => container.args[container.args.indexOf(name) + 1];
const portOf = (name) => container.ports.find((port) => port.name === name)?.containerPort;
check(portOf('protocol') === 7600 && portOf('http') === 7601, 'the container exposes striderd\'s ports 7600 and 7601');
check(option('--host') === '0.0.0.0', 'striderd listens beyond loopback');
check(container.readinessProbe.httpGet.path === '/readyz' && portOf(container.readinessProbe.httpGet.port) === 7601,
  'readiness is /readyz on the HTTP port');
check(container.livenessProbe.httpGet.path === '/livez' && portOf(container.livenessProbe.httpGet.port) === 7601,
  'liveness is /livez on the HTTP port');

const serverHeader = fs.readFileSync(path.join(root, 'server', 'src', 'server.h'), 'utf8');
const drainSeconds = Number(serverHeader.match(/drain_timeout\{(\d+)\}/)[1]);
const [sleep, preStopSeconds] = container.lifecycle.preStop.exec.command;
check(sleep === 'sleep' && Number(preStopSeconds) + drainSeconds < pod.terminationGracePeriodSeconds,
  `preStop (${preStopSeconds} s) and the drain (${drainSeconds} s) end inside the grace period (${pod.terminationGracePeriodSeconds} s)`);

check(container.securityContext.readOnlyRootFilesystem === true && container.securityContext.allowPrivilegeEscalation === false,
  'the root filesystem is read-only, no privilege escalation');
check(pod.securityContext.runAsNonRoot === true && pod.securityContext.runAsUser > 0, 'the pod runs as a non-root user');
check(container.resources.requests.cpu && container.resources.requests.memory && container.resources.limits.memory,
  'CPU and memory are requested, memory limited');
check(option('--threads') === container.resources.requests.cpu, 'striderd has as many threads as CPUs requested');
const limitBytes = Number(container.resources.limits.memory.replace(/Mi$/, '')) * 2 ** 20;
check(Number(option('--max-memory-bytes')) < limitBytes, 'the memory budget is below the memory limit');

const mount = container.volumeMounts.find((candidate) => candidate.mountPath === option('--models'));
const volume = pod.volumes.find((candidate) => candidate.name === mount?.name);
check(mount?.readOnly === true && volume?.configMap?.name === configMap.metadata.name,
  `--models ${option('--models')} is the ConfigMap ${configMap.metadata.name}, read-only`);
const little = fs.readFileSync(path.join(root, 'models', 'little.xml'), 'utf8');
check(configMap.data['little.xml'] === little, 'the ConfigMap holds the models directory\'s files as they are');

const labels = deployment.spec.template.metadata.labels;
const selects = (selector) => Object.entries(selector).every(([key, value]) => labels[key] === value);
check(selects(deployment.spec.selector.matchLabels), 'the Deployment selects its own pods');
check(selects(objects.Service.spec.selector), 'the Service selects the Deployment\'s pods');
check(objects.Service.spec.ports.every((port) => portOf(port.targetPort) !== undefined), 'the Service\'s ports are the container\'s');
check(selects(objects.PodDisruptionBudget.spec.selector.matchLabels), 'the PodDisruptionBudget covers the Deployment\'s pods');
const target = objects.HorizontalPodAutoscaler.spec.scaleTargetRef;
check(target.kind === 'Deployment' && target.name === deployment.metadata.name, 'the autoscaler scales the Deployment');
check(objects.HorizontalPodAutoscaler.spec.minReplicas >= 2, 'the autoscaler keeps at least two replicas, so that one may go');
