// SPDX-License-Identifier: MIT
// HTTP and WebSocket clients in a few lines (Node 20 has no WebSocket client built in), raw enough to send
// what a browser never would: any Host, Origin or request target exactly as written, binary and invalid
// UTF-8 frames, frames above the limit, floods. They keep what comes back: status, headers, messages and
// the close code; a message the server split into fragments is joined.
import crypto from 'node:crypto';
import net from 'node:net';
import { until } from './support.mjs';

/** One raw HTTP exchange: writes `text`, resolves to what arrived until the peer closed (or 3 s). */
export function rawRequest(port, text, { address = '127.0.0.1', timeoutMs = 3000 } = {}) {
  return new Promise((resolve, reject) => {
    const socket = net.connect(port, address);
    let data = Buffer.alloc(0);
    socket.on('connect', () => socket.write(text));
    socket.on('data', (chunk) => {
      data = Buffer.concat([data, chunk]);
    });
    socket.on('end', () => resolve(data));
    socket.on('error', (e) => (data.length ? resolve(data) : reject(e)));
    setTimeout(() => {
      socket.destroy();
      resolve(data);
    }, timeoutMs);
  });
}

/** A reply split into status, head (lower-case header names → values) and body. */
export function parseReply(reply) {
  const split = reply.indexOf('\r\n\r\n');
  const head = reply.subarray(0, split < 0 ? reply.length : split).toString();
  const headers = {};
  for (const line of head.split('\r\n').slice(1)) {
    const colon = line.indexOf(':');
    if (colon > 0) headers[line.slice(0, colon).trim().toLowerCase()] = line.slice(colon + 1).trim();
  }
  return { status: Number(head.split(' ')[1]), head, headers, body: split < 0 ? Buffer.alloc(0) : reply.subarray(split + 4) };
}

/** GET (or `method`) of `target` with `host` as the Host header (null: none). */
export async function get(port, target, { method = 'GET', host = `127.0.0.1:${port}`, address } = {}) {
  const hostLine = host === null ? '' : `Host: ${host}\r\n`;
  return parseReply(await rawRequest(port, `${method} ${target} HTTP/1.1\r\n${hostLine}Connection: close\r\n\r\n`, { address }));
}

/** One WebSocket frame, masked as a client must. */
export function frame(payload, { opcode = 1, fin = true, mask = true } = {}) {
  const data = Buffer.isBuffer(payload) ? payload : Buffer.from(payload);
  const first = (fin ? 0x80 : 0) | opcode;
  const m = mask ? 0x80 : 0;
  let header;
  if (data.length < 126) {
    header = Buffer.from([first, m | data.length]);
  } else if (data.length < 65536) {
    header = Buffer.from([first, m | 126, data.length >> 8, data.length & 0xff]);
  } else {
    header = Buffer.alloc(10);
    header[0] = first;
    header[1] = m | 127;
    header.writeBigUInt64BE(BigInt(data.length), 2);
  }
  if (!mask) return Buffer.concat([header, data]);
  const key = crypto.randomBytes(4);
  const masked = Buffer.alloc(data.length);
  for (let i = 0; i < data.length; i += 1) masked[i] = data[i] ^ key[i % 4];
  return Buffer.concat([header, key, masked]);
}

export class RawWebSocket {
  /**
   * Opens /ws. `host` is the Host header, `origin` the Origin (null: none sent; default the page's own),
   * `protocols` the Sec-WebSocket-Protocol list. Resolves once the reply's head arrived, whatever its status.
   */
  static open(port, { address = '127.0.0.1', host = `${address}:${port}`, origin = `http://${host}`, protocols = null,
    target = '/ws' } = {}) {
    return new Promise((resolve, reject) => {
      const socket = net.connect(port, address);
      const key = crypto.randomBytes(16).toString('base64');
      let buffer = Buffer.alloc(0);
      let ws = null;
      socket.on('connect', () => {
        const lines = [`GET ${target} HTTP/1.1`, `Host: ${host}`, 'Upgrade: websocket', 'Connection: Upgrade',
          `Sec-WebSocket-Key: ${key}`, 'Sec-WebSocket-Version: 13'];
        if (origin !== null) lines.push(`Origin: ${origin}`);
        if (protocols !== null) lines.push(`Sec-WebSocket-Protocol: ${protocols.join(', ')}`);
        socket.write(`${lines.join('\r\n')}\r\n\r\n`);
      });
      socket.on('data', (chunk) => {
        if (ws) return ws.feed(chunk);
        buffer = Buffer.concat([buffer, chunk]);
        const split = buffer.indexOf('\r\n\r\n');
        if (split < 0) return undefined;
        const reply = parseReply(buffer);
        ws = new RawWebSocket(socket, reply);
        resolve(ws);
        return ws.feed(buffer.subarray(split + 4));
      });
      socket.on('close', () => {
        if (!ws) reject(new Error('connection closed before a reply'));
      });
      socket.on('error', (e) => {
        if (!ws) reject(e);
      });
    });
  }

  constructor(socket, reply) {
    Object.assign(this, { socket, status: reply.status, head: reply.head, headers: reply.headers, body: reply.body });
    this.pending = Buffer.alloc(0);
    this.messages = []; // text messages, parsed (unparsable ones as { type: '<not JSON>', text })
    this.fragments = null; // the frames of a message that is not complete yet (Beast splits above 4 KiB)
    this.received = 0; // text messages received so far
    this.closeCode = null; // of the close frame the server sent
    this.ended = false; // the TCP connection is gone
    socket.on('close', () => {
      this.ended = true;
    });
  }

  feed(chunk) {
    if (this.status !== 101) {
      this.body = Buffer.concat([this.body, chunk]);
      return;
    }
    this.pending = Buffer.concat([this.pending, chunk]);
    for (;;) {
      if (this.pending.length < 2) return;
      let length = this.pending[1] & 0x7f;
      let offset = 2;
      if (length === 126) {
        if (this.pending.length < 4) return;
        length = this.pending.readUInt16BE(2);
        offset = 4;
      } else if (length === 127) {
        if (this.pending.length < 10) return;
        length = Number(this.pending.readBigUInt64BE(2));
        offset = 10;
      }
      if (this.pending.length < offset + length) return;
      const fin = (this.pending[0] & 0x80) !== 0;
      let opcode = this.pending[0] & 0x0f;
      let payload = this.pending.subarray(offset, offset + length);
      this.pending = this.pending.subarray(offset + length);
      if (opcode === 1 && !fin) {
        this.fragments = [payload];
        continue;
      }
      if (opcode === 0 && this.fragments) {
        this.fragments.push(payload);
        if (!fin) continue;
        payload = Buffer.concat(this.fragments);
        this.fragments = null;
        opcode = 1;
      }
      if (opcode === 1) {
        this.received += 1;
        const text = payload.toString();
        try {
          this.messages.push(JSON.parse(text));
        } catch {
          this.messages.push({ type: '<not JSON>', text });
        }
      } else if (opcode === 8) {
        this.closeCode = payload.length >= 2 ? payload.readUInt16BE(0) : 1005;
        this.closeReason = payload.subarray(2).toString();
      } else if (opcode === 9) {
        this.raw(frame(payload, { opcode: 10 })); // pong, as a browser answers a ping
      }
    }
  }

  /** A text frame (or any opcode) with `payload`. */
  send(payload, opcode = 1) {
    this.raw(frame(payload, { opcode }));
  }

  raw(bytes) {
    if (!this.socket.destroyed) this.socket.write(bytes);
  }

  /** The next message of `type` (and `accept`), taken out of the messages received. */
  async next(type, timeoutMs = 5000, accept = () => true) {
    return until(() => {
      const i = this.messages.findIndex((m) => m.type === type && accept(m));
      return i >= 0 ? this.messages.splice(i, 1)[0] : null;
    }, timeoutMs, `a "${type}" message`);
  }

  /** Resolves to the close code once the server closed the connection. */
  async closedBy(timeoutMs = 5000) {
    await until(() => this.ended, timeoutMs, 'the server to close the WebSocket');
    return this.closeCode;
  }

  close() {
    this.socket.destroy();
  }
}
