//! `/rosout` as rcl writes it: the logger name is the node's fully qualified name without the
//! leading `/` and with `.` for `/` (`/plant1/twin_a` logs as `plant1.twin_a`, a node in the root
//! namespace as its bare name), and `function` names the calling function (ros2-client's
//! `rosout!` writes `<unknown_func>` and the node's base name).

use ros2_client::builtin_interfaces::Time;
use ros2_client::log::LogLevel;
use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};

/// The rcl logger name of the node with fully qualified name `fqn`.
pub fn logger_name(fqn: &str) -> String {
    fqn.trim_start_matches('/').replace('/', ".")
}

/// The path of the function that contains `f` (an item declared inside it), closures removed:
/// `gearbox_twin::node::twin_loop` from `gearbox_twin::node::twin_loop::{{closure}}::f`.
pub fn enclosing_function(type_name_of_f: &'static str) -> &'static str {
    let mut name = type_name_of_f.strip_suffix("::f").unwrap_or(type_name_of_f);
    while let Some(outer) = name.strip_suffix("::{{closure}}") {
        name = outer;
    }
    name
}

/// The path of the function this expands in (see [`enclosing_function`]).
#[macro_export]
macro_rules! function_path {
    () => {{
        fn f() {}
        fn type_name_of<T>(_: T) -> &'static str {
            std::any::type_name::<T>()
        }
        $crate::node::log::enclosing_function(type_name_of(f))
    }};
}

/// Logs to `/rosout` through a [`Logger`], with this file, line and function.
#[macro_export]
macro_rules! twin_log {
    ($logger:expr, $lvl:expr, $($arg:tt)+) => {
        $logger.log(
            $lvl,
            &std::format!($($arg)+),
            std::file!(),
            $crate::function_path!(),
            std::line!(),
        )
    };
}

/// A node's `/rosout` logger, named as rcl names it.
pub struct Logger {
    handle: NodeLoggingHandle,
    name: String,
}

impl Logger {
    pub fn new(node: &ros2_client::Node) -> Self {
        Logger {
            handle: node.logging_handle(),
            name: logger_name(&node.fully_qualified_name()),
        }
    }

    /// The logger name (`plant1.twin_a`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Publishes one `rcl_interfaces/msg/Log` (stamped with the system time, as rcutils
    /// stamps log records).
    pub fn log(&self, level: LogLevel, msg: &str, file: &str, function: &str, line: u32) {
        self.handle
            .rosout_raw(Time::now(), level, &self.name, msg, file, function, line);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_as_rcl() {
        assert_eq!(logger_name("/plant1/twin_a"), "plant1.twin_a");
        assert_eq!(logger_name("/gearbox_twin"), "gearbox_twin");
        assert_eq!(logger_name("/a/b/c"), "a.b.c");
    }

    #[test]
    fn function_is_the_enclosing_function() {
        assert_eq!(
            crate::function_path!(),
            "gearbox_twin::node::log::tests::function_is_the_enclosing_function"
        );
        let in_closure = || crate::function_path!();
        assert_eq!(
            in_closure(),
            "gearbox_twin::node::log::tests::function_is_the_enclosing_function"
        );
    }
}
