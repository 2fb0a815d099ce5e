//! Reading a text file with a size limit checked while reading, not from the file's reported
//! length: `/dev/zero`, a FIFO or a growing file cannot make it read without end.

use std::io::Read;
use std::path::Path;

/// Why a text file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be opened or read (missing, a folder, no permission).
    #[error("{path}: cannot read it: {reason}")]
    Unreadable {
        /// The path as given.
        path: String,
        /// The system's reason.
        reason: String,
    },
    /// It holds more than the limit.
    #[error("{path}: more than {limit} bytes, too large for {what}")]
    TooLarge {
        /// The path as given.
        path: String,
        /// The limit (bytes).
        limit: u64,
        /// What the file was read as.
        what: &'static str,
    },
    /// It is not UTF-8 text.
    #[error("{path}: not UTF-8 text (is it a binary file?)")]
    NotText {
        /// The path as given.
        path: String,
    },
}

/// The text of `path`, at most `limit` bytes, read as `what` (for messages).
pub fn read_text(path: &Path, limit: u64, what: &'static str) -> Result<String, ReadError> {
    let shown = path.display().to_string();
    let unreadable = |e: std::io::Error| ReadError::Unreadable {
        path: shown.clone(),
        reason: e.to_string(),
    };
    let file = std::fs::File::open(path).map_err(unreadable)?;
    if file.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(ReadError::Unreadable {
            path: shown,
            reason: "it is a folder".to_owned(),
        });
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            path: shown,
            limit,
            what,
        });
    }
    let mut text = String::from_utf8(bytes).map_err(|_| ReadError::NotText { path: shown })?;
    // A UTF-8 byte-order mark (spreadsheets write one) is no part of the first line's text.
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let path = std::env::temp_dir().join(format!("siloflow-bom-{}.csv", std::process::id()));
        std::fs::write(&path, "\u{feff}time,mass\n").unwrap();
        let text = read_text(&path, 100, "a data table").unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(text, "time,mass\n");
    }

    #[test]
    fn endless_files_stop_at_the_limit() {
        #[cfg(unix)]
        {
            let error = read_text(Path::new("/dev/zero"), 1 << 16, "a scene").unwrap_err();
            assert!(matches!(error, ReadError::TooLarge { .. }), "{error}");
        }
        let error = read_text(Path::new("/nonexistent/scene.toml"), 10, "a scene").unwrap_err();
        assert!(
            error
                .to_string()
                .starts_with("/nonexistent/scene.toml: cannot read it")
        );
        let error = read_text(Path::new("."), 10, "a scene").unwrap_err();
        assert!(error.to_string().contains("folder"), "{error}");
    }
}
