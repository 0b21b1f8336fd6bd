//! A parameter's value, type, numeric range and descriptor as the ROS parameter services carry
//! them, what a change affects, and why a value is rejected.

/// A parameter value (the subset of ROS parameter types the node uses).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Integer(i64),
    Double(f64),
    String(String),
    DoubleArray(Vec<f64>),
    Bool(bool),
}

/// The type of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    Integer,
    Double,
    String,
    DoubleArray,
    Bool,
}

/// What part of the engine a change affects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamChange {
    Settings,
    Model,
    Errors,
    /// Read at start only: the parameter is read-only (the parameter services refuse to change
    /// it; the params file and `-p` set it).
    Startup,
    /// What `/diagnostics` says (hardware_id), from the next publication on.
    Diagnostics,
}

/// A numeric range as rcl_interfaces/ParameterDescriptor carries it (step 0: continuous).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NumericRange {
    None,
    /// rcl_interfaces/IntegerRange, both ends included.
    Integer {
        from: i64,
        to: i64,
    },
    /// rcl_interfaces/FloatingPointRange, both ends included (for arrays: of each element).
    FloatingPoint {
        from: f64,
        to: f64,
    },
}

/// What `describe_parameters` answers for one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptor {
    pub name: &'static str,
    pub kind: ParamKind,
    pub description: &'static str,
    /// The range in words (rcl_interfaces' `additional_constraints`).
    pub constraints: String,
    pub read_only: bool,
    pub range: NumericRange,
}

/// Why a parameter value was rejected: names the parameter and its valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("parameter `{name}` = {value}: valid range is {range}")]
    OutOfRange {
        name: String,
        value: String,
        range: String,
    },
    #[error("parameter `{name}` has type {expected:?}; got {got}")]
    Type {
        name: String,
        expected: ParamKind,
        got: String,
    },
    #[error("unknown parameter `{name}`")]
    Unknown { name: String },
    #[error("params file {path}: {message}")]
    File { path: String, message: String },
}
