//! The `#[pymethods]` block of an immutable (`frozen`) class: its own methods and the copies,
//! which are the object itself (written once here for every such class).

/// `#[pymethods] impl $class { own methods; __copy__; __deepcopy__ }`.
macro_rules! frozen_methods {
    ($class:ty, $($own:tt)*) => {
        #[pymethods]
        impl $class {
            $($own)*

            /// Immutable: the copy is the object itself.
            fn __copy__(slf: Py<Self>) -> Py<Self> {
                slf
            }

            /// Immutable: the copy is the object itself.
            fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, pyo3::types::PyDict>) -> Py<Self> {
                slf
            }
        }
    };
}

pub(crate) use frozen_methods;
