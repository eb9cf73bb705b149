// A striderd WebSocket connection (proto/PROTOCOL.md): requests answered by promises matched on
// `id`, stream events handed to a callback.

export class ServerError extends Error {
  constructor(op, error) {
    super(`${op}: ${error.message}${error.field ? ` (${error.field})` : ''}`);
    this.code = error.code;
    this.field = error.field;
  }
}

export class Connection {
  // onEvent(event) gets every stream event; onClose() runs once when the socket closes.
  constructor(url, { onEvent, onClose }) {
    this.socket = new WebSocket(url);
    this.nextId = 1;
    this.pending = new Map();
    this.socket.addEventListener('message', (message) => this.receive(message.data, onEvent));
    this.socket.addEventListener('close', () => {
      for (const { reject } of this.pending.values()) reject(new Error('connection closed'));
      this.pending.clear();
      onClose();
    });
    this.opened = new Promise((resolve, reject) => {
      this.socket.addEventListener('open', resolve, { once: true });
      this.socket.addEventListener('error', () => reject(new Error(`cannot connect to ${url}`)), { once: true });
    });
  }

  // Sends one request; resolves with its result, rejects with a ServerError.
  request(op, fields = {}) {
    if (this.socket.readyState !== WebSocket.OPEN) return Promise.reject(new Error('connection closed'));
    const id = this.nextId++;
    this.socket.send(JSON.stringify({ id, op, ...fields }));
    return new Promise((resolve, reject) => this.pending.set(id, { op, resolve, reject }));
  }

  close() {
    this.socket.close();
  }

  receive(text, onEvent) {
    const message = JSON.parse(text);
    if (message.event !== undefined) {
      onEvent(message);
      return;
    }
    const waiting = this.pending.get(message.id);
    if (!waiting) return;
    this.pending.delete(message.id);
    if (message.ok) waiting.resolve(message.result);
    else waiting.reject(new ServerError(waiting.op, message.error));
  }
}

// The server's /ws on the host that served the page.
export function serverUrl(location) {
  return `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
}
