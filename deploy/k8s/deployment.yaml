# striderd replicas. Each pod serves the protocol on 7600 (TCP) and HTTP/WebSocket on 7601; a
# client's streams live on the replica it is connected to (README: "Kubernetes").
#
# Shutdown: on deletion the pod leaves the Service's endpoints while preStop sleeps 5 s, then
# SIGTERM makes striderd unready, stop accepting and drain its connections for at most 4 s
# (server/src/server.h, drain_timeout): 9 s, inside the 30 s grace period.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: striderd
  labels:
    app.kubernetes.io/name: strider
    app.kubernetes.io/component: striderd
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: strider
      app.kubernetes.io/component: striderd
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: strider
        app.kubernetes.io/component: striderd
    spec:
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: striderd
          image: localhost/strider:latest
          imagePullPolicy: IfNotPresent
          # Threads as many as the CPUs requested (a container sees every core of its node); the
          # memory budget below the memory limit, so that past it new work is refused as
          # overloaded before the kernel kills the pod.
          args: ["--host", "0.0.0.0", "--models", "/models", "--threads", "2",
                 "--max-memory-bytes", "1073741824"]
          env:
            - name: STRIDER_TOKEN
              valueFrom:
                secretKeyRef:
                  name: strider-token
                  key: token
                  optional: true
          ports:
            - name: protocol
              containerPort: 7600
              protocol: TCP
            - name: http
              containerPort: 7601
              protocol: TCP
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 2
            failureThreshold: 1
          livenessProbe:
            httpGet:
              path: /livez
              port: http
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          lifecycle:
            preStop:
              exec:
                command: ["sleep", "5"]
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              memory: 1536Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: models
              mountPath: /models
              readOnly: true
      volumes:
        # deploy/k8s/models-configmap.py DIR writes it; without it the replicas serve the embedded
        # Little humanoid.
        - name: models
          configMap:
            name: strider-models
            optional: true
