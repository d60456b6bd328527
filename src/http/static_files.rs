//! The dashboard: the plain HTML/JS/CSS of `static/` (DESIGN.md §1, no build step),
//! embedded in the binary with `include_bytes!` so `railwear serve` works from any directory.
//!
//! - `GET /` — the single-page dashboard (`static/index.html`; hash routes `#/`,
//!   `#/campaign/{id}`, `#/analysis`).
//! - `GET /static/{file}` — its assets by flat name (`app.js`, `sweeps.js`, `style.css`, and the vendored
//!   uPlot 1.6.32 files `uPlot.iife.min.js`, `uPlot.min.css`, `uPlot.LICENSE`); 404 otherwise.
//! - `GET /validation` — the committed validation report (`docs/VALIDATION.md`,
//!   written by `railwear validate --out docs`) as `text/markdown`.

use axum::Router;
use axum::extract::Path;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

use super::ApiError;

/// One embedded file: URL name, content type, bytes.
struct Asset {
    name: &'static str,
    content_type: &'static str,
    body: &'static [u8],
}

const INDEX: &[u8] = include_bytes!("../../static/index.html");
/// The committed validation report (kept current by tests/validate.rs).
const VALIDATION: &str = include_str!("../../docs/VALIDATION.md");

/// The assets served under `/static/`.
const ASSETS: &[Asset] = &[
    Asset {
        name: "app.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../static/app.js"),
    },
    Asset {
        name: "sweeps.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../static/sweeps.js"),
    },
    Asset {
        name: "style.css",
        content_type: "text/css; charset=utf-8",
        body: include_bytes!("../../static/style.css"),
    },
    Asset {
        name: "uPlot.iife.min.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../static/vendor/uplot/uPlot.iife.min.js"),
    },
    Asset {
        name: "uPlot.min.css",
        content_type: "text/css; charset=utf-8",
        body: include_bytes!("../../static/vendor/uplot/uPlot.min.css"),
    },
    Asset {
        name: "uPlot.LICENSE",
        content_type: "text/plain; charset=utf-8",
        body: include_bytes!("../../static/vendor/uplot/LICENSE"),
    },
];

/// Routes of the dashboard: `/`, `/static/{file}` and `/validation`.
pub fn router() -> Router {
    Router::new()
        .route("/", get(index))
        .route("/static/{file}", get(asset))
        .route("/validation", get(validation))
}

async fn validation() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/markdown; charset=utf-8"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        VALIDATION,
    )
        .into_response()
}

async fn index() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        INDEX,
    )
        .into_response()
}

async fn asset(Path(file): Path<String>) -> Response {
    match ASSETS.iter().find(|a| a.name == file) {
        Some(a) => (
            [
                (header::CONTENT_TYPE, a.content_type),
                (header::CACHE_CONTROL, "no-cache"),
            ],
            a.body,
        )
            .into_response(),
        None => {
            ApiError::new(StatusCode::NOT_FOUND, "path", format!("no dashboard file {file}")).into_response()
        }
    }
}
