//! The node's asynchronous runtime: one tokio current-thread runtime, driven on a thread of its
//! own (`ros2`), that serves SIGINT / SIGTERM (they set the stop flag the node's loops poll,
//! for a clean shutdown: publishers, subscriptions and the DDS participant are dropped in
//! order, the bag is finished, the process exits 0), ros2-client's spinner (discovery,
//! `/clock`) and the parameter services.
//!
//! What stays an OS thread of its own, and why: the twin thread is a paced loop that must
//! never wait behind another task; the recorder blocks on the disk; the live estimator is
//! CPU-bound for seconds at a time. Each of them would stall a single-threaded runtime, and
//! a multi-threaded one would only add scheduling between them and the model.

use std::future::Future;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tokio::signal::unix::{SignalKind, signal};

/// The runtime thread and the stop flag its signal handling sets. Dropping it stops the
/// runtime: the tasks spawned on it are dropped, and the thread is joined.
pub struct Runtime {
    handle: tokio::runtime::Handle,
    stop: Arc<AtomicBool>,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Runtime {
    /// Builds the runtime, registers SIGINT and SIGTERM (from here on they set the stop flag
    /// instead of ending the process) and starts the `ros2` thread.
    pub fn start() -> std::io::Result<Runtime> {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_io()
            .enable_time()
            .build()?;
        // Registered before the thread starts, so a signal that comes at once is not lost.
        let (mut interrupt, mut terminate) = {
            let _entered = runtime.enter();
            (
                signal(SignalKind::interrupt())?,
                signal(SignalKind::terminate())?,
            )
        };
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let (shutdown, mut shut) = tokio::sync::oneshot::channel::<()>();
        let handle = runtime.handle().clone();
        let thread = std::thread::Builder::new()
            .name("ros2".into())
            .spawn(move || {
                // Spawned tasks run while this future is driven; a signal only sets the flag,
                // the tasks go on serving until the node has shut down and drops the runtime.
                runtime.block_on(async move {
                    loop {
                        tokio::select! {
                            _ = interrupt.recv() => flag.store(true, Ordering::SeqCst),
                            _ = terminate.recv() => flag.store(true, Ordering::SeqCst),
                            _ = &mut shut => break,
                        }
                    }
                });
            })?;
        Ok(Runtime {
            handle,
            stop,
            shutdown: Some(shutdown),
            thread: Some(thread),
        })
    }

    /// The flag SIGINT and SIGTERM set.
    pub fn stop(&self) -> &AtomicBool {
        &self.stop
    }

    /// Runs `task` on the runtime thread.
    pub fn spawn<F>(&self, task: F) -> tokio::task::JoinHandle<F::Output>
    where
        F: Future + Send + 'static,
        F::Output: Send + 'static,
    {
        self.handle.spawn(task)
    }
}

impl Drop for Runtime {
    fn drop(&mut self) {
        if let Some(s) = self.shutdown.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    /// A SIGTERM sent to the process sets the flag and ends nothing else: spawned tasks keep
    /// running, and the runtime stops only when dropped. (One test raises the signal, so the
    /// process-wide registration is not raced by another test.)
    #[test]
    fn sigterm_sets_the_stop_flag_and_tasks_keep_running() {
        let rt = Runtime::start().expect("runtime");
        let (tx, rx) = std::sync::mpsc::channel();
        rt.spawn(async move {
            loop {
                if tx.send(()).is_err() {
                    break;
                }
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
        });
        rx.recv_timeout(Duration::from_secs(10))
            .expect("the task ran");
        assert!(!rt.stop().load(Ordering::SeqCst));
        // SAFETY: raise() delivers SIGTERM to this process, whose disposition the runtime
        // has replaced; it does not end the process.
        assert_eq!(unsafe { libc::raise(libc::SIGTERM) }, 0);
        let deadline = Instant::now() + Duration::from_secs(10);
        while !rt.stop().load(Ordering::SeqCst) {
            assert!(Instant::now() < deadline, "SIGTERM did not set the flag");
            std::thread::sleep(Duration::from_millis(1));
        }
        // Still served after the signal.
        while rx.try_recv().is_ok() {}
        rx.recv_timeout(Duration::from_secs(10))
            .expect("the task still runs after SIGTERM");
        drop(rt);
        while rx.try_recv().is_ok() {}
        assert!(
            rx.recv_timeout(Duration::from_secs(10)).is_err(),
            "dropped with the runtime"
        );
    }
}
