//! The server's replies: JSON bodies, and errors as JSON that name the field, its value, the
//! allowed range and the message, with the HTTP status of their kind.

use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use siloflow::check::Problem;
use siloflow::core::SceneError;

use crate::failure::Failure;

/// A JSON body with status 200.
pub struct Json(pub Vec<u8>);

impl IntoResponse for Json {
    fn into_response(self) -> Response {
        ([(header::CONTENT_TYPE, "application/json")], self.0).into_response()
    }
}

/// An SVG body with status 200.
pub struct Svg(pub Vec<u8>);

impl IntoResponse for Svg {
    fn into_response(self) -> Response {
        ([(header::CONTENT_TYPE, "image/svg+xml")], self.0).into_response()
    }
}

/// What went wrong, as the body `{"error": {...}}` says it.
#[derive(Debug, Serialize)]
pub struct ErrorBody {
    /// `bad_input` (400), `not_found` (404), `too_large` (413), `busy` (503) or `internal` (500).
    pub kind: &'static str,
    /// The message the command line would print.
    pub message: String,
    /// The dotted field at fault, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// The value given, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<String>,
    /// The allowed range, with units, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub allowed: Option<String>,
    /// The line in the scene text (from 1), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// The column in that line (characters, from 1), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<usize>,
}

/// An error reply: its status and body.
#[derive(Debug)]
pub struct ApiError {
    status: StatusCode,
    body: Box<ErrorBody>,
}

impl ApiError {
    /// An error of `kind` with `status` and `message` only.
    pub fn plain(status: StatusCode, kind: &'static str, message: String) -> Self {
        Self {
            status,
            body: Box::new(ErrorBody {
                kind,
                message,
                field: None,
                value: None,
                allowed: None,
                line: None,
                column: None,
            }),
        }
    }

    /// Bad input (400) described by `message`.
    pub fn bad_input(message: String) -> Self {
        Self::plain(StatusCode::BAD_REQUEST, "bad_input", message)
    }

    /// A scene that does not load: its field, value, range and place where known.
    pub fn scene(error: &SceneError) -> Self {
        let mut reply = Self::bad_input(error.to_string());
        let at = error.location();
        reply.body.line = at.map(|l| l.line);
        reply.body.column = at.map(|l| l.column);
        match error {
            SceneError::Field { error, .. } => {
                reply.body.field = Some(error.field.clone());
                reply.body.allowed = Some(error.allowed.clone());
                reply.body.value = match &error.problem {
                    Problem::OutOfRange { value } => Some(siloflow::check::number(*value)),
                    Problem::NotAllowed { given } => Some(given.clone()),
                    Problem::Missing => None,
                };
            }
            SceneError::Syntax { field, .. } => reply.body.field.clone_from(field),
        }
        reply
    }
}

impl From<Failure> for ApiError {
    fn from(failure: Failure) -> Self {
        match failure {
            Failure::BadInput(message) => Self::bad_input(message),
            Failure::Internal(message) => {
                Self::plain(StatusCode::INTERNAL_SERVER_ERROR, "internal", message)
            }
            Failure::ClosedPipe => Self::plain(
                StatusCode::INTERNAL_SERVER_ERROR,
                "internal",
                "the reply could not be written".into(),
            ),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        #[derive(Serialize)]
        struct Wrapped<'a> {
            error: &'a ErrorBody,
        }
        let body = serde_json::to_vec(&Wrapped { error: &self.body }).unwrap_or_else(|_| {
            br#"{"error":{"kind":"internal","message":"cannot write the error"}}"#.to_vec()
        });
        (
            self.status,
            [(header::CONTENT_TYPE, "application/json")],
            body,
        )
            .into_response()
    }
}
