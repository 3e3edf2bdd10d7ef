//! File-system helpers shared by the writers: parent directories and error mapping.

use std::path::Path;

use crate::error::Error;

/// An [`Error::Io`] naming `path`.
pub(crate) fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// An [`Error::Io`] naming `path`, for a failure that is not an `std::io::Error` itself
/// (an encoder or renderer error); the message is kept.
pub(crate) fn io_failure(path: &Path, message: impl std::fmt::Display) -> Error {
    io_error(path, std::io::Error::other(message.to_string()))
}

/// Creates the parent directories of `path` if it has any that are missing.
pub(crate) fn create_parent_dirs(path: &Path) -> Result<(), Error> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn io_error_names_the_path() {
        let e = io_failure(Path::new("a/b.png"), "broken");
        assert_eq!(e.to_string(), "a/b.png: broken");
    }

    #[test]
    fn bare_file_name_needs_no_directory() {
        assert!(create_parent_dirs(Path::new("plain.csv")).is_ok());
    }
}
