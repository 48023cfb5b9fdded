/// The one error type of `sinew-viewer`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewerError {
    #[error(transparent)]
    Model(#[from] sinew_model::ModelError),
    #[error(transparent)]
    Plot(#[from] sinew_plot::PlotError),
    #[error("{}: cannot create the folder: {source}", path.display())]
    Folder { path: std::path::PathBuf, source: std::io::Error },
    /// Inconsistent input data (`what`: the scene or table).
    #[error("{what}: {msg}")]
    Input { what: String, msg: String },
}
