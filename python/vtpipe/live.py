"""Live streams from a running graph's view server: the Foxglove WebSocket protocol
(foxglove.websocket.v1), read with python3-websockets (10.4) on an asyncio loop in a
background thread, so the API is plain blocking Python. See docs/python_live.md.

    import vtpipe
    with vtpipe.connect("ws://127.0.0.1:8765") as live:
        for topic, log_time_ns, message in live:
            print(topic, message.header.seq)

Protobuf channels are decoded with classes built from each channel's advertised
FileDescriptorSet, by the same builder (and cache) as vtpipe.Log.
"""

import asyncio
import base64
import json
import queue
import struct
import threading
import warnings
from collections import namedtuple

from . import _schema

SUBPROTOCOL = "foxglove.websocket.v1"
_MESSAGE_DATA, _TIME = 0x01, 0x02
_DATA_HEADER = struct.Struct("<IQ")  # subscription id, log time ns (after the opcode)
_U64 = struct.Struct("<Q")

Channel = namedtuple("Channel", "id topic schema_name encoding schema_encoding")
Channel.__doc__ = "An advertised channel: id, topic (\"/stage/port\"), schema name, encodings."
Message = namedtuple("Message", "topic log_time_ns message")
Message.__doc__ = ("One message: its topic, log time (ns) and the decoded message (protobuf "
                   "message; dict for json channels; bytes when it does not decode).")
Status = namedtuple("Status", "level message")
Status.__doc__ = "A status message of the server: level 0 info, 1 warning, 2 error."


class ConnectError(ConnectionError):
    """No live stream: no server answered, the handshake was refused, or a requested topic
    is not advertised. `url` and `reason` name what failed."""

    def __init__(self, url, reason):
        super().__init__(f"{url}: {reason}")
        self.url = url
        self.reason = reason


class StatusWarning(UserWarning):
    """A warning or error status message sent by the server."""


_CLOSED = object()  # queue sentinel: the connection ended


def connect(url="ws://127.0.0.1:8765", topics=None, timeout_s=5.0, max_queue=100_000):
    """A LiveClient connected to `url`, subscribed to `topics` (a list of "/stage/port"
    topics; None: every channel, also those advertised later; []: none yet, see
    `channels` and `subscribe`). At most `max_queue` received messages wait unread; beyond
    that the oldest is dropped and counted in `dropped`. Raises ConnectError within about
    timeout_s when that is not possible."""
    return LiveClient(url, topics, timeout_s, max_queue)


class LiveClient:
    """A connection to a live view server; iterate it for Message(topic, log_time_ns,
    message) in arrival order. At most max_queue messages wait until read: a reader that
    falls behind loses the oldest, counted in `dropped` (the server also drops, per
    client, when its own queue for this client is full)."""

    def __init__(self, url="ws://127.0.0.1:8765", topics=None, timeout_s=5.0,
                 max_queue=100_000):
        if max_queue < 1:
            raise ValueError(f"max_queue must be at least 1, got {max_queue}")
        self.url = url
        self.timeout_s = timeout_s
        self.max_queue = max_queue
        self.dropped = 0  # messages dropped unread because max_queue were waiting
        self.server_info = None  # the serverInfo message, a dict
        self.status = []  # Status of every status message received
        self.time_ns = None  # the last time message (servers with the "time" capability)
        self.closed_reason = None  # why the connection ended, once it has
        self._lock = threading.Lock()
        self._channels = {}  # channel id -> Channel
        self._decoders = {}  # channel id -> bytes -> message
        self._subscriptions = {}  # subscription id -> channel id
        self._subscription_of = {}  # channel id -> subscription id
        self._next_subscription = 1
        self._subscribe_all = topics is None
        self._queue = queue.Queue()
        self._ws = None
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, name="vtpipe-live",
                                        daemon=True)
        self._thread.start()
        try:
            self._call(self._open(topics))
        except BaseException:
            self._stop_loop()
            raise

    # -- the caller's side -------------------------------------------------------------

    @property
    def channels(self):
        """The channels advertised now, by id."""
        with self._lock:
            return [self._channels[k] for k in sorted(self._channels)]

    def subscribe(self, topics):
        """Subscribes to more topics (a topic or a list); KeyError naming the advertised
        topics when one is not advertised."""
        if isinstance(topics, str):
            topics = [topics]
        by_topic = {c.topic: c.id for c in self.channels}
        missing = [t for t in topics if t not in by_topic]
        if missing:
            raise KeyError(f"{self.url}: not advertised: {', '.join(missing)} (channels: "
                           f"{', '.join(sorted(by_topic)) or 'none'})")
        self._call(self._subscribe([by_topic[t] for t in topics]))

    def recv(self, timeout_s=None):
        """The next Message; None when timeout_s passed without one. EOFError once the
        connection has ended and every received message was read."""
        try:
            item = self._queue.get(timeout=timeout_s)
        except queue.Empty:
            return None
        if item is _CLOSED:
            self._queue.put(_CLOSED)
            raise EOFError(f"{self.url}: connection closed ({self.closed_reason})")
        channel, decode, log_time_ns, payload = item
        try:
            message = decode(payload)
        except Exception:
            message = payload
        return Message(channel.topic, log_time_ns, message)

    def __iter__(self):
        return self

    def __next__(self):
        while True:  # short waits, so that Ctrl-C is seen at once
            try:
                message = self.recv(0.25)
            except EOFError:
                raise StopIteration from None
            if message is not None:
                return message

    def close(self):
        """Closes the connection (idempotent); iteration ends after the queued messages."""
        if self._loop.is_closed():
            return
        if self._loop.is_running():
            try:
                self._call(self._close("closed by the client"), timeout_s=2.0)
            except Exception:
                pass
        self._stop_loop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        state = f"closed: {self.closed_reason}" if self.closed_reason else "open"
        return f"vtpipe.LiveClient({self.url!r}, {len(self._channels)} channels, {state})"

    def _call(self, coroutine, timeout_s=None):
        future = asyncio.run_coroutine_threadsafe(coroutine, self._loop)
        return future.result(timeout_s)

    def _stop_loop(self):
        if self._loop.is_running():
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(5.0)
        if not self._loop.is_running() and not self._loop.is_closed():
            self._loop.close()

    # -- the loop's side ---------------------------------------------------------------

    async def _open(self, topics):
        import websockets

        try:
            self._ws = await asyncio.wait_for(
                websockets.connect(self.url, subprotocols=[SUBPROTOCOL], max_size=None,
                                   open_timeout=self.timeout_s, ping_interval=None),
                self.timeout_s)
        except asyncio.TimeoutError:
            raise ConnectError(self.url, f"no answer within {self.timeout_s} s") from None
        except websockets.exceptions.InvalidStatusCode as e:
            raise ConnectError(self.url, f"handshake refused: HTTP {e.status_code}") from None
        except websockets.exceptions.InvalidURI:
            raise ConnectError(self.url, "not a ws:// URL") from None
        except websockets.exceptions.InvalidHandshake as e:
            raise ConnectError(self.url, f"handshake failed: {e}") from None
        except ConnectionRefusedError:
            raise ConnectError(self.url, "connection refused (no server listening)") from None
        except OSError as e:
            raise ConnectError(self.url, f"cannot connect: {e.strerror or e}") from None
        if self._ws.subprotocol != SUBPROTOCOL:
            await self._ws.close()
            raise ConnectError(self.url, f"the server did not accept the {SUBPROTOCOL} "
                               "subprotocol")
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.timeout_s

        def ready():
            if self.server_info is None:
                return False
            if not topics:  # every channel, or none yet: wait for the first advertise
                return bool(self._channels) or loop.time() > first_advert_deadline
            return all(t in {c.topic for c in self._channels.values()} for t in topics)

        first_advert_deadline = deadline  # reset once serverInfo arrived
        while not ready():
            left = deadline - loop.time()
            if self.server_info is not None and not topics:
                left = min(left, first_advert_deadline - loop.time())
            if left <= 0:
                break
            try:
                data = await asyncio.wait_for(self._ws.recv(), left)
            except asyncio.TimeoutError:
                break
            except websockets.exceptions.ConnectionClosed as e:
                raise ConnectError(self.url, f"the server closed the connection ({e})") from None
            had_info = self.server_info is not None
            await self._handle(data)
            if not had_info and self.server_info is not None:
                # A server with no channel advertises none: wait at most 1 s for them.
                first_advert_deadline = min(deadline, loop.time() + 1.0)
        if self.server_info is None:
            await self._ws.close()
            raise ConnectError(self.url, f"no serverInfo within {self.timeout_s} s")
        if topics:
            advertised = {c.topic: c.id for c in self._channels.values()}
            missing = [t for t in topics if t not in advertised]
            if missing:
                await self._ws.close()
                raise ConnectError(self.url, f"not advertised within {self.timeout_s} s: "
                                   f"{', '.join(missing)} (channels: "
                                   f"{', '.join(sorted(advertised)) or 'none'})")
            await self._subscribe([advertised[t] for t in topics])
        self._reader = asyncio.ensure_future(self._read())

    async def _read(self):
        import websockets

        try:
            async for data in self._ws:
                await self._handle(data)
            self._closed(f"code {self._ws.close_code}")
        except websockets.exceptions.ConnectionClosed as e:
            self._closed(str(e))
        except Exception as e:  # a malformed frame: end the stream, say why
            self._closed(f"{type(e).__name__}: {e}")
            await self._ws.close()

    def _closed(self, reason):
        if self.closed_reason is None:
            self.closed_reason = reason
            self._queue.put(_CLOSED)

    async def _close(self, reason):
        if self._ws is not None:
            await self._ws.close()
            reader = getattr(self, "_reader", None)
            if reader is not None:
                reader.cancel()
        self._closed(reason)

    async def _subscribe(self, channel_ids):
        new = []
        with self._lock:
            for cid in channel_ids:
                if cid in self._subscription_of or cid not in self._channels:
                    continue
                sid = self._next_subscription
                self._next_subscription += 1
                self._subscriptions[sid] = cid
                self._subscription_of[cid] = sid
                new.append({"id": sid, "channelId": cid})
        if new:
            await self._ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))

    async def _handle(self, data):
        if isinstance(data, str):
            await self._handle_json(json.loads(data))
        elif data and data[0] == _MESSAGE_DATA and len(data) >= 1 + _DATA_HEADER.size:
            sid, log_time_ns = _DATA_HEADER.unpack_from(data, 1)
            with self._lock:
                cid = self._subscriptions.get(sid)
                channel = self._channels.get(cid)
                decode = self._decoders.get(cid)
            if channel is not None:
                if self._queue.qsize() >= self.max_queue:
                    try:
                        self._queue.get_nowait()  # the oldest waiting
                        self.dropped += 1
                    except queue.Empty:  # the reader took it meanwhile
                        pass
                self._queue.put((channel, decode, log_time_ns, data[13:]))
        elif data and data[0] == _TIME and len(data) >= 1 + _U64.size:
            self.time_ns = _U64.unpack_from(data, 1)[0]

    async def _handle_json(self, msg):
        op = msg.get("op")
        if op == "serverInfo":
            self.server_info = msg
        elif op == "status":
            status = Status(int(msg.get("level", 0)), str(msg.get("message", "")))
            self.status.append(status)
            if status.level >= 1:
                kind = "error" if status.level >= 2 else "warning"
                warnings.warn(f"{self.url}: server {kind}: {status.message}", StatusWarning,
                              stacklevel=2)
        elif op == "advertise":
            added = []
            with self._lock:
                for c in msg.get("channels", []):
                    channel = Channel(c["id"], c["topic"], c.get("schemaName", ""),
                                      c.get("encoding", ""), c.get("schemaEncoding", ""))
                    self._channels[channel.id] = channel
                    self._decoders[channel.id] = _decoder(channel, c.get("schema", ""))
                    added.append(channel.id)
            if self._subscribe_all:
                await self._subscribe(added)
        elif op == "unadvertise":
            with self._lock:
                for cid in msg.get("channelIds", []):
                    self._channels.pop(cid, None)
                    self._decoders.pop(cid, None)
                    sid = self._subscription_of.pop(cid, None)
                    self._subscriptions.pop(sid, None)


def _decoder(channel, schema):
    """bytes -> message for one channel: a protobuf class from its FileDescriptorSet (the
    builder vtpipe.Log uses), json.loads, or bytes when neither applies."""
    if channel.encoding == "protobuf" and channel.schema_encoding in ("protobuf", ""):
        try:
            cls = _schema.schemas(base64.b64decode(schema)).classes.get(channel.schema_name)
        except Exception:
            cls = None
        if cls is not None:
            return cls.FromString
    elif channel.encoding == "json":
        return json.loads
    return bytes
