# Voluntary disruptions (node drains, upgrades) take one replica at a time.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: striderd
  labels:
    app.kubernetes.io/name: strider
    app.kubernetes.io/component: striderd
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: strider
      app.kubernetes.io/component: striderd
