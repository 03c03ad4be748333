use std::fmt;

/// Why a scene could not be loaded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneError {
    /// The file could not be read.
    Io {
        /// The file.
        file: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not a valid scene.
    Parse {
        /// The file (or the label given for inline text).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was expected there.
        message: String,
    },
    /// A scene-wide value is out of range.
    Parameter {
        /// What is wrong.
        message: String,
    },
    /// A body (or a generator) has an invalid value.
    Body {
        /// Which body: its index, name or generator.
        body: String,
        /// What is wrong.
        message: String,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Io { file, message } => write!(f, "{file}: {message}"),
            SceneError::Parse {
                file,
                line,
                column,
                message,
            } => write!(f, "{file}:{line}:{column}: {message}"),
            SceneError::Parameter { message } => write!(f, "scene: {message}"),
            SceneError::Body { body, message } => write!(f, "{body}: {message}"),
        }
    }
}

impl std::error::Error for SceneError {}
