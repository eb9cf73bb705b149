# More replicas as the CPU the streams take grows. A running stream stays where it is: new
# connections reach the new replicas, and scaling in closes connections that clients resume.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: striderd
  labels:
    app.kubernetes.io/name: strider
    app.kubernetes.io/component: striderd
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: striderd
  minReplicas: 3
  maxReplicas: 12
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 120
