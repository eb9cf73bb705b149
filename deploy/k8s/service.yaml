# One address for the replicas: the protocol on 7600, HTTP, WebSocket and the viewer on 7601. A
# connection stays on the replica it reached; spread crowds by opening several connections.
apiVersion: v1
kind: Service
metadata:
  name: striderd
  labels:
    app.kubernetes.io/name: strider
    app.kubernetes.io/component: striderd
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: strider
    app.kubernetes.io/component: striderd
  ports:
    - name: protocol
      port: 7600
      targetPort: protocol
      protocol: TCP
    - name: http
      port: 7601
      targetPort: http
      protocol: TCP
