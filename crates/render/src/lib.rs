//! # bhf-render: the figures of bhf-stitch
//!
//! **Owns** turning meshes, maps and fields into pictures: an in-memory RGB [`Image`], its
//! PNG encoding ([`Image::to_png`]), exact-coverage triangle rasterization
//! ([`rasterize_triangle`]), the 2D figures of a map between planar meshes
//! ([`draw_checker_map`], [`draw_scalar_field`], [`draw_face_field`], [`draw_edges`],
//! [`draw_polyline`], [`colorbar`]), textured orthographic renders of 3D surfaces
//! ([`render_textured_surface`] with [`checker_texture`] or [`RasterTexture`]; any shading
//! with [`render_surface`], which also tells what is in sight), text
//! ([`Image::draw_text`], in the embedded DejaVu Sans), layout ([`hstack`], [`vstack`],
//! [`titled`]) and log-log line plots ([`loglog_plot`]).
//!
//! **May depend on** the `png` encoder, `ab_glyph` (glyph outlines), `tiny-skia`
//! (antialiased strokes), `plotters` (plot axes, colour-bar ticks) and the standard library.
//! Triangles are rasterized here ([`rasterize_triangle`]): fields need each pixel's
//! barycentric weights and meshes need each pixel centre owned by exactly one face. It depends on no
//! other bhf crate: meshes come in as plain slices (`&[[usize; 3]]` faces, `&[[f64; 2]]` or
//! `&[[f64; 3]]` positions). It does **no file I/O**: PNG bytes are returned and the caller
//! writes them (atomically).
//!
//! Conventions: images are row-major with row 0 at the top; continuous pixel coordinates put
//! pixel `(x, y)`'s centre at `(x + 0.5, y + 0.5)`; plane coordinates are y up and reach
//! pixels through a [`View2`]. Drawing is deterministic, skips non-finite coordinates and
//! out-of-range indices instead of panicking, and a face covers exactly the pixels whose
//! centres it contains, so a mesh leaves no gaps or double draws along shared edges.
//!
//! ```
//! use bhf_render::{colorbar, draw_checker_map, draw_edges, hstack, Colormap, Image, View2, WHITE};
//! // A unit square in two triangles, mapped by a shear.
//! let source = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
//! let image: Vec<[f64; 2]> = source.iter().map(|&[x, y]| [x + 0.5 * y, y]).collect();
//! let triangles = [[0, 1, 2], [0, 2, 3]];
//! let view = View2::fit(&image, 256, 256, 0.05);
//! let mut img = Image::new(256, 256, WHITE);
//! draw_checker_map(&mut img, &view, &triangles, &source, &image, 8.0, &[]);
//! draw_edges(&mut img, &view, &triangles, &image, [0, 0, 0]);
//! let legend = colorbar(256, 60, [0.0, 1.0], Colormap::Viridis, "|mu|");
//! let figure = hstack(&[img, legend], 8, WHITE);
//! let png: Vec<u8> = figure.to_png(); // the caller writes these bytes
//! assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
//! ```

mod colorbar;
mod colormap;
mod font;
mod image;
mod plane;
mod plot;
mod raster;
mod stroke;
mod surface;
mod texture;
mod view;

pub use colorbar::{colorbar, format_tick};
pub use colormap::{category_color, Colormap};
pub use font::{text_size, GLYPH_HEIGHT, GLYPH_WIDTH};
pub use image::{hstack, mix, titled, vstack, Image, Rgb, BLACK, WHITE};
pub use plane::{
    draw_checker_map, draw_edges, draw_face_field, draw_polyline, draw_scalar_field, draw_segments,
    CHECKER_DARK, CHECKER_LIGHT, FLIP_RED, TINT_STRENGTH,
};
pub use plot::{loglog_plot, Series};
pub use raster::rasterize_triangle;
pub use surface::{render_surface, render_textured_surface, Camera, SurfaceImage};
pub use texture::{checker_texture, RasterTexture, TEXTURE_DARK, TEXTURE_LIGHT};
pub use view::View2;
