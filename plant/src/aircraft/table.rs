//! One declaration per key of a file table: [`file_table!`] writes the serde struct and the
//! [`Schema`](crate::config::Schema) the raw table is checked against (key, allowed range and
//! unit, required or optional) from a single line per field, so the two cannot disagree and a
//! new key is one edit.

use crate::jsbsim::BrakeGroup;

use super::{AutobrakeLevelFile, GearKind, GearRole, SidePart};

/// Whether a file key of this type must be present: `Option<T>` and arrays of tables may be
/// absent (an array field carries `#[serde(default)]`), every other value is required.
pub(crate) trait Presence {
    /// True when the schema requires the key.
    const REQUIRED: bool;

    /// Whether this value is an absent optional key (left out of the `Debug` form, as the
    /// file leaves it out).
    #[inline]
    fn absent(&self) -> bool {
        false
    }
}

impl<T> Presence for Option<T> {
    const REQUIRED: bool = false;

    #[inline]
    fn absent(&self) -> bool {
        self.is_none()
    }
}

impl Presence for Vec<SidePart> {
    const REQUIRED: bool = false;
}

macro_rules! required {
    ($($t:ty),* $(,)?) => {
        $(impl Presence for $t {
            const REQUIRED: bool = true;
        })*
    };
}

required!(
    f64,
    bool,
    String,
    Vec<f64>,
    GearRole,
    GearKind,
    BrakeGroup,
    Vec<AutobrakeLevelFile>
);

/// Declares a file table once: each field line `name: Type = Kind` gives the struct field
/// (with its doc and attributes), and the schema entry keyed by the field's name, in the same
/// order (the order the checks run and messages list the keys). `Option<T>` fields are
/// optional keys, the rest required (see [`Presence`]). Fields after `derived` are formed at
/// load, not read from the file (`#[serde(skip)]`, no schema entry). The `Debug` form is the
/// derived one except that an absent optional key is left out (so a new optional table does
/// not change how the files that lack it print).
macro_rules! file_table {
    (
        $(#[$meta:meta])*
        pub struct $name:ident;
        $(#[$schema_meta:meta])*
        $schema_vis:vis static $schema:ident;
        {
            $(
                $(#[$field_meta:meta])*
                $field_vis:vis $field:ident: $ty:ty = $kind:expr,
            )*
        }
        $(
            derived {
                $(
                    $(#[$derived_meta:meta])*
                    $derived_vis:vis $derived:ident: $derived_ty:ty,
                )*
            }
        )?
    ) => {
        $(#[$meta])*
        #[derive(Clone, PartialEq, serde::Deserialize, serde::Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $(
                $(#[$field_meta])*
                $field_vis $field: $ty,
            )*
            $($(
                $(#[$derived_meta])*
                #[serde(skip)]
                $derived_vis $derived: $derived_ty,
            )*)?
        }

        impl std::fmt::Debug for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let mut s = f.debug_struct(stringify!($name));
                $(
                    if !$crate::aircraft::table::Presence::absent(&self.$field) {
                        s.field(stringify!($field), &self.$field);
                    }
                )*
                $($(
                    s.field(stringify!($derived), &self.$derived);
                )*)?
                s.finish()
            }
        }

        $(#[$schema_meta])*
        $schema_vis static $schema: $crate::config::Schema = $crate::config::Schema {
            fields: &[$(
                $crate::config::Field {
                    key: stringify!($field),
                    kind: $kind,
                    required: <$ty as $crate::aircraft::table::Presence>::REQUIRED,
                },
            )*],
        };
    };
}

pub(super) use file_table;
