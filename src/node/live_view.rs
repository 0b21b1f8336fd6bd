//! `run --foxglove [ADDR]`: a live view of the twin without any ROS install. A WebSocket
//! server of the maintained `foxglove` crate (the Foxglove SDK) serves every topic the node
//! publishes as a channel with message encoding `cdr` and a `ros2msg` schema, the same
//! [`MessageInfo::schema`](crate::msgs::MessageInfo::schema) text and [`to_cdr`] bytes that a
//! `--record` bag stores (one mechanism: the `.msg` files), under the topic names the node uses
//! on DDS (after its namespace and remapping). Foxglove opens it as a "Foxglove WebSocket"
//! connection and decodes the messages with the schemas, as it decodes a bag.
//!
//! The twin thread never waits on it. [`LiveView::offer`] checks (one atomic load) whether any
//! client is subscribed to the message's channel; if so it hands a copy to the forwarding
//! thread over a bounded queue ([`HANDOFF_DEPTH`]) without blocking: a full queue drops the
//! message and counts it (`messages_dropped` on the `<node>: foxglove` status of
//! `/diagnostics`). The forwarding thread encodes (CDR) and logs the message to the SDK, whose
//! server queues it per client (at most [`CLIENT_BACKLOG`] messages; a client that cannot keep
//! up loses its oldest, inside the SDK, which does not count them: its 0.30 API has no counter)
//! and writes it on the socket from its own tokio runtime.
//!
//! Protocol: the SDK's server negotiates the WebSocket subprotocol `foxglove.sdk.v1` (or
//! `foxglove.sdk.v1.1`), the Foxglove WebSocket protocol once named `foxglove.websocket.v1`,
//! with the same messages (`serverInfo`, `advertise`, `subscribe`, binary message data: opcode
//! 0x01, subscription id u32 LE, log time u64 LE, payload). A client that offers only the old
//! name is refused by the SDK (HTTP 400).

use super::{Names, NodeError};
use crate::msgs::{self, CdrError, MESSAGE_ENCODING, MessageInfo, RosMessage, SCHEMA_ENCODING};
use msgs::diagnostic_msgs::{DiagnosticStatus as D, KeyValue};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::Duration;

/// The address `--foxglove` serves on when given without one: loopback, Foxglove's default
/// port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Messages the twin thread may have handed over and the forwarding thread not yet taken
/// (about half a second of the twin's outputs at 100 windows/s).
pub const HANDOFF_DEPTH: usize = 256;

/// Messages the SDK's server queues per client before it drops the oldest (its
/// `message_backlog_size`; about two seconds of the twin's outputs).
pub const CLIENT_BACKLOG: usize = 1024;

/// How long shutdown waits for the server's tasks (closing the clients' connections).
const SHUTDOWN_WAIT: Duration = Duration::from_secs(3);

/// Parses the address of `--foxglove`: `IP:PORT`, an IPv4 address or a bracketed IPv6 address
/// and a port in [0, 65535] (0: the OS picks one; the node prints the one it got).
pub fn parse_addr(text: &str) -> Result<SocketAddr, String> {
    text.trim().parse::<SocketAddr>().map_err(|_| {
        format!(
            "--foxglove `{text}`: valid is IP:PORT, an IPv4 address or a bracketed IPv6 address \
             and a port in [0, 65535] (e.g. {DEFAULT_ADDR}, the default, or [::1]:8765)"
        )
    })
}

/// A message handed to the forwarding thread, encoded there.
trait Cdr: Send {
    fn cdr(&self) -> Result<Vec<u8>, CdrError>;
}

impl<T: RosMessage> Cdr for T {
    fn cdr(&self) -> Result<Vec<u8>, CdrError> {
        msgs::to_cdr(self)
    }
}

struct Item {
    channel: Arc<foxglove::RawChannel>,
    log_time: u64,
    message: Box<dyn Cdr>,
}

/// One served topic.
struct Served {
    info: &'static MessageInfo,
    channel: Arc<foxglove::RawChannel>,
}

/// The topic of every message type the node publishes (`estimated_errors` only when the live
/// estimator runs), relative to the namespace, with its type.
pub fn topics(identify: bool) -> Vec<(&'static str, &'static MessageInfo)> {
    use crate::record::recorder::topics::*;
    let mut t = vec![
        (BEARING_LOADS, msgs::BearingLoads::INFO),
        (CRITICAL_STRESS, msgs::CriticalStress::INFO),
        (WAVEFORM, msgs::BearingLoadWaveform::INFO),
        (RESIDUALS, msgs::LoadResiduals::INFO),
        (STATUS, msgs::TwinStatus::INFO),
        (DIAGNOSTICS, msgs::diagnostic_msgs::DiagnosticArray::INFO),
    ];
    if identify {
        t.push(("estimated_errors", msgs::EstimatedErrors::INFO));
    }
    t
}

/// The running live view: the SDK's server, its channels and the forwarding thread.
pub struct LiveView {
    served: Vec<Served>,
    tx: Option<mpsc::SyncSender<Item>>,
    forwarder: Option<std::thread::JoinHandle<()>>,
    server: Option<foxglove::WebSocketServerHandle>,
    /// Keeps the channels and the server bound together for the view's life.
    _context: Arc<foxglove::Context>,
    /// The address bound (the port the OS picked for port 0).
    addr: SocketAddr,
    handed_over: u64,
    dropped: u64,
    /// `dropped` at the last [`status`](Self::status), to say whether messages were dropped
    /// since.
    dropped_reported: u64,
    /// Messages the forwarding thread could not encode.
    encode_failures: Arc<AtomicU64>,
}

impl LiveView {
    /// Starts the server on `addr` with a channel for each of the node's topics ([`topics`],
    /// named through `names`); `server_name` is what clients show (the node's name).
    pub fn start(
        addr: SocketAddr,
        names: &Names,
        identify: bool,
        server_name: &str,
    ) -> Result<Self, NodeError> {
        let fail = |what: String| NodeError::Foxglove(format!("--foxglove {addr}: {what}"));
        let context = foxglove::Context::new();
        let mut served = Vec::new();
        for (path, info) in topics(identify) {
            let channel = context
                .channel_builder(names.absolute(path))
                .message_encoding(MESSAGE_ENCODING)
                .schema(foxglove::Schema::new(
                    info.ros_name,
                    SCHEMA_ENCODING,
                    info.schema.as_bytes(),
                ))
                .build_raw()
                .map_err(|e| fail(format!("channel {path}: {e}")))?;
            served.push(Served { info, channel });
        }
        let server = foxglove::WebSocketServer::new()
            .context(&context)
            .name(server_name)
            .bind(addr.ip().to_string(), addr.port())
            .message_backlog_size(CLIENT_BACKLOG)
            .start_blocking()
            .map_err(|e| fail(e.to_string()))?;
        let bound = SocketAddr::new(addr.ip(), server.port());
        let (tx, rx) = mpsc::sync_channel::<Item>(HANDOFF_DEPTH);
        let encode_failures = Arc::new(AtomicU64::new(0));
        let failures = Arc::clone(&encode_failures);
        let forwarder = std::thread::Builder::new()
            .name("foxglove".into())
            .spawn(move || {
                // Ends when the twin drops the sender.
                for item in rx {
                    match item.message.cdr() {
                        Ok(bytes) => item.channel.log_with_meta(
                            &bytes,
                            foxglove::PartialMetadata {
                                log_time: Some(item.log_time),
                            },
                        ),
                        Err(_) => {
                            failures.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                }
            })
            .map_err(|e| fail(format!("forwarding thread: {e}")))?;
        Ok(LiveView {
            served,
            tx: Some(tx),
            forwarder: Some(forwarder),
            server: Some(server),
            _context: context,
            addr: bound,
            handed_over: 0,
            dropped: 0,
            dropped_reported: 0,
            encode_failures,
        })
    }

    /// The address served (with the port bound).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The URL a Foxglove client opens.
    pub fn url(&self) -> String {
        format!("ws://{}", self.addr)
    }

    /// Hands `msg`, published at ROS time `now` [ns], to the clients subscribed to its topic,
    /// without waiting: nothing happens when none is, and a full hand-off queue drops it
    /// (counted). A type the view does not serve is ignored.
    pub fn offer<T: RosMessage>(&mut self, now: i64, msg: &T) {
        // By name: `T::INFO` is a constant, whose address may differ between uses.
        let Some(s) = self
            .served
            .iter()
            .find(|s| s.info.ros_name == T::INFO.ros_name)
        else {
            return;
        };
        if !s.channel.has_sinks() {
            return;
        }
        let Some(tx) = &self.tx else { return };
        let item = Item {
            channel: Arc::clone(&s.channel),
            log_time: now.max(0) as u64,
            message: Box::new(msg.clone()),
        };
        match tx.try_send(item) {
            Ok(()) => self.handed_over += 1,
            Err(_) => self.dropped += 1,
        }
    }

    /// Messages handed to the forwarding thread so far.
    pub fn handed_over(&self) -> u64 {
        self.handed_over
    }

    /// Messages dropped because the hand-off queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The `<name>: foxglove` status of `/diagnostics` (`name`: the node's fully qualified
    /// name): OK, or WARN when messages were dropped since the last status.
    pub fn status(&mut self, name: &str, hardware_id: &str) -> D {
        let kv = |key: &str, value: String| KeyValue {
            key: key.into(),
            value,
        };
        let clients = self.server.as_ref().map_or(0, |s| s.client_count());
        let new_drops = self.dropped - self.dropped_reported;
        self.dropped_reported = self.dropped;
        let failures = self.encode_failures.load(Ordering::Relaxed);
        let (level, message) = if new_drops > 0 {
            (
                D::WARN,
                format!(
                    "serving {}; {new_drops} messages dropped since the last status (the \
                     hand-off queue of {HANDOFF_DEPTH} was full)",
                    self.url()
                ),
            )
        } else {
            (
                D::OK,
                format!(
                    "serving {} ({clients} client{})",
                    self.url(),
                    if clients == 1 { "" } else { "s" }
                ),
            )
        };
        D {
            level,
            name: format!("{name}: foxglove"),
            message,
            hardware_id: hardware_id.into(),
            values: vec![
                kv("url", self.url()),
                kv("clients", clients.to_string()),
                kv("channels", self.served.len().to_string()),
                kv("messages_handed_over", self.handed_over.to_string()),
                kv("messages_dropped", self.dropped.to_string()),
                kv("encode_failures", failures.to_string()),
            ],
        }
    }

    /// Stops forwarding and the server (its clients' connections are closed), waiting at most
    /// a few seconds for the server's tasks.
    pub fn shutdown(&mut self) {
        self.tx = None;
        if let Some(f) = self.forwarder.take() {
            let _ = f.join();
        }
        if let Some(server) = self.server.take() {
            let waiting = server.stop();
            let (done_tx, done_rx) = mpsc::channel();
            let waiter = std::thread::Builder::new()
                .name("foxglove-stop".into())
                .spawn(move || {
                    waiting.wait_blocking();
                    let _ = done_tx.send(());
                });
            if waiter.is_ok() {
                let _ = done_rx.recv_timeout(SHUTDOWN_WAIT);
            }
        }
        for s in &self.served {
            s.channel.close();
        }
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        self.shutdown();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_are_ip_and_port_and_bad_ones_name_the_flag() {
        assert_eq!(
            parse_addr(DEFAULT_ADDR).unwrap(),
            "127.0.0.1:8765".parse().unwrap()
        );
        assert_eq!(parse_addr("[::1]:9000").unwrap().port(), 9000);
        for bad in ["localhost:8765", "127.0.0.1", "127.0.0.1:70000", "8765", ""] {
            let e = parse_addr(bad).unwrap_err();
            assert_eq!(
                e,
                format!(
                    "--foxglove `{bad}`: valid is IP:PORT, an IPv4 address or a bracketed IPv6 \
                     address and a port in [0, 65535] (e.g. 127.0.0.1:8765, the default, or \
                     [::1]:8765)"
                )
            );
        }
    }

    #[test]
    fn every_published_type_is_served_once() {
        let t = topics(true);
        let mut names: Vec<_> = t.iter().map(|(n, _)| *n).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 7);
        let mut types: Vec<_> = t.iter().map(|(_, i)| i.ros_name).collect();
        types.sort();
        types.dedup();
        assert_eq!(
            types.len(),
            7,
            "offer finds a channel by type: one type per topic"
        );
        assert_eq!(topics(false).len(), 6);
    }
}
