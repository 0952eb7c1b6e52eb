//! The interactive viewer: a winit window drawn by the wgpu renderer (a
//! scene's solids in one pass, each in its colour). Drag to
//! orbit, scroll to zoom; the solid's file is watched and every save is
//! recompiled, keeping the last good solid on screen when the new text has
//! errors (or the file is gone or half-written). A file with errors opens
//! too: the window shows the background, its title says so, and the solid
//! appears with the first save that compiles.

use super::camera::{
    Camera, View, ORBIT_DEGREES_PER_PIXEL, ORBIT_PHI_RANGE_DEG, SECTION_STEP,
    WHEEL_PIXELS_PER_STEP, ZOOM_PER_STEP,
};
use super::gpu::{GpuError, GpuRenderer};
use super::proxy::{ProxyPipeline, ProxyTargets};
use super::scene::{GpuScene, SceneRenderer};
use super::{Draw, GpuPipeline, Pipeline, Progress, RenderOptions, Renderer};
use crate::solid::Solid;
use crate::{Compiled, Method};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// The keys, for the README and the window title (`[ ]` only with a
/// section: see [`controls`]).
pub const CONTROLS: &str = "drag: orbit · scroll: zoom · M: method · S: shading · [ ]: move the section · P: screenshot · R: reset view · F: frame the solid · Esc, Q: quit";

/// The keys that do something in a viewer with or without a section plane.
pub fn controls(section: bool) -> String {
    if section {
        CONTROLS.to_string()
    } else {
        CONTROLS.replace(" · [ ]: move the section", "")
    }
}

/// What the watched file compiled to.
pub struct Loadable {
    /// Its solids (one, or a scene's), each with its colour where the file
    /// gives one.
    pub solids: Vec<(Compiled, Option<[f64; 3]>)>,
    /// Whether the file is written as a scene: its solids are drawn
    /// together, each in its colour (one solid of a plain file by its own
    /// pipeline, as `tpps render` draws it).
    pub scene: bool,
}

/// What a reload read: the file compiled (`None` when it has errors, which
/// the reload reports), and the files it read (the file and those it
/// imports), whose saves reload it next.
pub struct Reloaded {
    /// The file compiled, where it did.
    pub file: Option<Loadable>,
    /// The files read.
    pub read: Vec<PathBuf>,
}

/// Recompiles the watched file with a method.
pub type Reload = Box<dyn FnMut(Method) -> Reloaded>;

/// The files a viewer reloads on: each as its folder (made absolute) and
/// its name, so that a file an editor replaces is still that file.
type Watched = Arc<std::sync::Mutex<Vec<(PathBuf, std::ffi::OsString)>>>;

/// Where `path` lies: its folder, made absolute, and its name.
fn place(path: &Path) -> Option<(PathBuf, std::ffi::OsString)> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some((
        std::fs::canonicalize(folder).ok()?,
        path.file_name()?.to_owned(),
    ))
}

/// What the viewer opens: the watched file, the first view and look, and
/// the window's size.
pub struct ViewerOptions {
    /// The solid's file, watched for saves.
    pub path: PathBuf,
    /// The view to start from, and to return to on R.
    pub view: View,
    /// The shading, samples, style and section to draw with.
    pub render: RenderOptions,
    /// The method the solid is compiled with at first (M switches it).
    pub method: Method,
    /// How the GPU draws the exact method, where asked; else frames by the
    /// proxies and a screenshot as `tpps render` draws a still.
    pub pipeline: Option<Pipeline>,
    /// The window's width in pixels when it opens.
    pub width: u32,
    /// The window's height in pixels when it opens.
    pub height: u32,
    /// Save the picture here after the last frame and quit.
    pub screenshot: Option<PathBuf>,
    /// Quit after drawing this many frames.
    pub frames: Option<u32>,
}

/// Why the viewer could not run, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No display server to open a window on.
    #[error("no display to open a window on (is DISPLAY or WAYLAND_DISPLAY set?)")]
    NoDisplay,
    /// The windowing system refused to open the window.
    #[error("cannot open a window: {0}")]
    Open(#[source] winit::error::EventLoopError),
    /// The windowing system failed while the window ran.
    #[error("the window failed: {0}")]
    Window(#[source] winit::error::EventLoopError),
    /// The file, or a folder it imports from, cannot be watched for saves.
    #[error("cannot watch `{}`: {source}", path.display())]
    Watch {
        /// What was to be watched.
        path: PathBuf,
        /// What the watcher said.
        #[source]
        source: notify::Error,
    },
    /// The window's surface offers no format to draw into.
    #[error("the window surface offers no format")]
    NoSurfaceFormat,
    /// What stopped the open window (its GPU, its surface, a screenshot),
    /// in words.
    #[error("{0}")]
    Stopped(String),
}

/// How to configure a window's `surface` of this size for `gpu`: a format
/// without sRGB where it offers one (the shader applies gamma itself),
/// vsync, its first alpha mode.
pub fn surface_config(
    surface: &wgpu::Surface,
    gpu: &GpuRenderer,
    size: PhysicalSize<u32>,
) -> Result<wgpu::SurfaceConfiguration, ViewerError> {
    let caps = surface.get_capabilities(&gpu.adapter);
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| !f.is_srgb())
        .or_else(|| caps.formats.first().copied())
        .ok_or(ViewerError::NoSurfaceFormat)?;
    Ok(wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        format,
        width: size.width.max(1),
        height: size.height.max(1),
        present_mode: wgpu::PresentMode::AutoVsync,
        desired_maximum_frame_latency: 2,
        alpha_mode: caps.alpha_modes[0],
        view_formats: vec![],
        color_space: Default::default(),
    })
}

/// Opens the window and runs until it is closed (or the frame limit);
/// `first` is the file as it first compiled, if it did.
pub fn run(options: ViewerOptions, first: Reloaded, reload: Reload) -> Result<(), ViewerError> {
    let event_loop = EventLoop::new().map_err(|e| match e {
        winit::error::EventLoopError::Os(_) | winit::error::EventLoopError::NotSupported(_) => {
            ViewerError::NoDisplay
        }
        e => ViewerError::Open(e),
    })?;
    let (sender, changes) = channel();
    let watched: Watched = Arc::default();
    let filter = Arc::clone(&watched);
    let watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        let Ok(event) = event else { return };
        let files = filter.lock().unwrap_or_else(|e| e.into_inner());
        if event
            .paths
            .iter()
            .any(|p| place(p).is_some_and(|at| files.contains(&at)))
        {
            let _ = sender.send(());
        }
    })
    .map_err(|source| ViewerError::Watch {
        path: options.path.clone(),
        source,
    })?;
    let loaded = first
        .file
        .map(|file| Loaded::new(file, &options.view, options.width, options.height));
    let mut app = Viewer {
        options,
        reload,
        loaded,
        watcher: Watcher {
            watcher,
            files: watched,
            folders: Vec::new(),
        },
        changes,
        drag: None,
        window: None,
        error: None,
        frames_drawn: 0,
        screenshots: 0,
    };
    // The file itself, even where it could not be read yet.
    let mut read = first.read;
    if !read.contains(&app.options.path) {
        read.push(app.options.path.clone());
    }
    app.watcher.watch(&read)?;
    event_loop.run_app(&mut app).map_err(ViewerError::Window)?;
    match app.error {
        Some(e) => Err(ViewerError::Stopped(e)),
        None => Ok(()),
    }
}

/// The view as the mouse turns and zooms it: an orbit with its target and
/// distance fixed.
#[derive(Clone, Copy)]
struct Orbit(View);

/// A file that compiled, and the orbit it is seen by.
struct Loaded {
    file: Loadable,
    orbit: Orbit,
    /// The samples and bounds of all its solids, gathered once a load (a
    /// scene's frame would gather them again).
    framing: (Vec<crate::geom::DVec3>, crate::solid::Bounds),
}

impl Loaded {
    fn new(file: Loadable, view: &View, width: u32, height: u32) -> Loaded {
        let orbit = Orbit(view.orbiting(&solids(&file), width, height));
        let framing = super::camera::framing(&solids(&file));
        Loaded {
            file,
            orbit,
            framing,
        }
    }

    /// Another save of the file, seen by the same orbit.
    fn replace(&mut self, file: Loadable) {
        self.framing = super::camera::framing(&solids(&file));
        self.file = file;
    }

    fn camera(&self, width: u32, height: u32) -> Camera {
        let (samples, bounds) = &self.framing;
        let view = self.orbit.0.with_azimuth(&solids(&self.file));
        view.camera_framing(samples, bounds, width, height)
    }

    /// The bounds of all its solids.
    fn bounds(&self) -> crate::solid::Bounds {
        self.framing.1
    }

    /// Whether every solid was compiled with sections.
    fn sectioned(&self) -> bool {
        self.file.solids.iter().all(|(c, _)| c.section)
    }
}

fn solids(file: &Loadable) -> Vec<&Solid> {
    file.solids.iter().map(|(c, _)| &c.solid).collect()
}

/// What draws the loaded file into the window.
enum Drawing {
    /// One solid, by its pipeline: the full-screen search until the proxies
    /// (where they are asked) are built.
    Solid(GpuPipeline, Proxies),
    /// A scene's solids, in one pass.
    Scene(GpuScene),
}

/// The proxies of a solid the window draws by the full-screen search in
/// the meantime ([`Pipeline::STILL`]: their shaders take longer to compile
/// than the first frame).
enum Proxies {
    /// None coming: asked for none, or taken.
    None,
    /// To be built once the first frame is shown (built beside it, on a
    /// machine of few cores, they would slow it).
    Waiting(Box<Compiled>, wgpu::TextureFormat),
    /// Being built on a thread, which gives up once `_wanted` is dropped
    /// (with the drawing: a file reloaded, the window closed).
    Building {
        built: Receiver<Result<GpuPipeline, GpuError>>,
        _wanted: Arc<()>,
    },
}

impl Drawing {
    fn new(
        gpu: &GpuRenderer,
        file: &Loadable,
        pipeline: Pipeline,
        format: wgpu::TextureFormat,
    ) -> Result<Drawing, String> {
        let drawing = match file.scene {
            true => {
                Drawing::Scene(GpuScene::of(gpu, &file.solids, format).map_err(|e| e.to_string())?)
            }
            false => {
                let compiled = &file.solids[0].0;
                // The paper's method is full-screen whatever is asked.
                let (first, proxies) =
                    match pipeline == Pipeline::Proxies && compiled.method == Method::Exact {
                        true => (
                            Pipeline::STILL,
                            Proxies::Waiting(Box::new(compiled.clone()), format),
                        ),
                        false => (pipeline, Proxies::None),
                    };
                let drawn =
                    GpuPipeline::new(gpu, compiled, first, format).map_err(|e| e.to_string())?;
                Drawing::Solid(drawn, proxies)
            }
        };
        Ok(drawing)
    }

    /// Draws by the proxies from now on where their build has finished.
    fn take_proxies(&mut self) {
        let Drawing::Solid(drawn, proxies) = self else {
            return;
        };
        let Proxies::Building { built, .. } = proxies else {
            return;
        };
        match built.try_recv() {
            Ok(Ok(pipeline)) => *drawn = pipeline,
            Ok(Err(e)) => {
                crate::stderr_line!(
                    "error: the proxies could not be built ({e}): the full-screen search draws on"
                )
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => return,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                crate::stderr_line!(
                    "error: the proxies' build stopped: the full-screen search draws on"
                )
            }
        }
        *proxies = Proxies::None;
    }

    /// Starts building the proxies, where they wait (after a frame).
    fn build_proxies(&mut self, gpu: &GpuRenderer) {
        let Drawing::Solid(_, proxies) = self else {
            return;
        };
        *proxies = match std::mem::replace(proxies, Proxies::None) {
            Proxies::Waiting(compiled, format) => {
                let (send, built) = channel();
                let gpu = gpu.clone();
                let token = Arc::new(());
                let wanted = Arc::downgrade(&token);
                std::thread::spawn(move || {
                    let wanted = || wanted.strong_count() > 0;
                    let made = ProxyPipeline::new_while(&gpu, &compiled, format, &wanted);
                    // The window may be gone by the time they are built.
                    let _ = send.send(made.map(|p| GpuPipeline::Proxies(Box::new(p))));
                });
                Proxies::Building {
                    built,
                    _wanted: token,
                }
            }
            other => other,
        };
    }
}

struct WindowState {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuRenderer,
    /// What draws the loaded file.
    drawing: Option<Drawing>,
    /// The proxy pass's textures, at the window's size.
    targets: Option<ProxyTargets>,
    /// A scene's depth attachment, at the window's size.
    depth: Option<wgpu::Texture>,
}

/// The file watcher and what it reloads on.
struct Watcher {
    watcher: notify::RecommendedWatcher,
    files: Watched,
    /// The folders watched (editors often save by replacing a file, so a
    /// file's folder is watched, not the file).
    folders: Vec<PathBuf>,
}

impl Watcher {
    /// Reloads on saves of `files` from now on.
    fn watch(&mut self, files: &[PathBuf]) -> Result<(), ViewerError> {
        let places: Vec<(PathBuf, std::ffi::OsString)> =
            files.iter().filter_map(|f| place(f)).collect();
        for (folder, _) in &places {
            if !self.folders.contains(folder) {
                notify::Watcher::watch(
                    &mut self.watcher,
                    folder,
                    notify::RecursiveMode::NonRecursive,
                )
                .map_err(|source| ViewerError::Watch {
                    path: folder.clone(),
                    source,
                })?;
                self.folders.push(folder.clone());
            }
        }
        *self.files.lock().unwrap_or_else(|e| e.into_inner()) = places;
        Ok(())
    }
}

struct Viewer {
    options: ViewerOptions,
    reload: Reload,
    watcher: Watcher,
    /// None until the file first compiles.
    loaded: Option<Loaded>,
    changes: Receiver<()>,
    drag: Option<(f64, f64)>,
    window: Option<WindowState>,
    error: Option<String>,
    frames_drawn: u32,
    screenshots: u32,
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.error = Some(message);
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<WindowState, String> {
        let title = self.title();
        let attributes = Window::default_attributes()
            .with_title(title)
            .with_inner_size(PhysicalSize::new(self.options.width, self.options.height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let gpu =
            GpuRenderer::with_instance(&instance, Some(&surface)).map_err(|e| e.to_string())?;
        let config =
            surface_config(&surface, &gpu, window.inner_size()).map_err(|e| e.to_string())?;
        surface.configure(&gpu.device, &config);
        let drawing = match &self.loaded {
            Some(loaded) => Some(Drawing::new(
                &gpu,
                &loaded.file,
                self.options.pipeline.unwrap_or_default(),
                config.format,
            )?),
            None => None,
        };
        Ok(WindowState {
            window,
            surface,
            config,
            gpu,
            drawing,
            targets: None,
            depth: None,
        })
    }

    /// The window's title: the file, whether it compiled, the keys.
    fn title(&self) -> String {
        let state = match &self.loaded {
            Some(_) => String::new(),
            None => " · not compiled yet: see the terminal, save to retry".to_string(),
        };
        let section = self.options.render.section.is_some();
        format!(
            "tpps · {}{state} · {}",
            self.options.path.display(),
            controls(section)
        )
    }

    /// The window's size, or the size it opens at.
    fn size(&self) -> (u32, u32) {
        self.window
            .as_ref()
            .map_or((self.options.width, self.options.height), |state| {
                (state.config.width, state.config.height)
            })
    }

    /// Points the orbit as `view` says, framed on the solid in the window.
    fn reframe(&mut self, view: &View) {
        let (width, height) = self.size();
        if let Some(loaded) = &mut self.loaded {
            loaded.orbit = Orbit(view.orbiting(&solids(&loaded.file), width, height));
        }
    }

    /// The orbit's view with its target and distance left to framing.
    fn unframed(&self) -> Option<View> {
        self.loaded.as_ref().map(|l| View {
            target: None,
            distance: None,
            ..l.orbit.0
        })
    }

    fn recompile(&mut self) {
        let reloaded = (self.reload)(self.options.method);
        let mut read = reloaded.read;
        read.insert(0, self.options.path.clone());
        if let Err(e) = self.watcher.watch(&read) {
            crate::stderr_line!("error: {e}");
        }
        let Some(file) = reloaded.file else {
            return;
        };
        let (width, height) = self.size();
        match &mut self.loaded {
            Some(loaded) => {
                let old = loaded.bounds();
                loaded.replace(file);
                let new = loaded.bounds();
                // A solid that grew, shrank or moved by a tenth of its size
                // is framed again, from the same direction.
                let moved = (old.center - new.center).length() + (old.radius - new.radius).abs();
                if moved > 0.1 * old.radius.max(new.radius) {
                    let view = self.unframed().expect("a solid is loaded");
                    self.reframe(&view);
                }
            }
            None => self.loaded = Some(Loaded::new(file, &self.options.view, width, height)),
        }
        let title = self.title();
        if let (Some(state), Some(loaded)) = (&mut self.window, &self.loaded) {
            let pipeline = self.options.pipeline.unwrap_or_default();
            match Drawing::new(&state.gpu, &loaded.file, pipeline, state.config.format) {
                Ok(d) => state.drawing = Some(d),
                Err(e) => crate::stderr_line!("error: {e}"),
            }
            state.window.set_title(&title);
            state.window.request_redraw();
        }
    }

    fn draw(&mut self, event_loop: &ActiveEventLoop) {
        let Some(state) = &mut self.window else {
            return;
        };
        let frame = match state.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return,
            _ => {
                state.surface.configure(&state.gpu.device, &state.config);
                state.window.request_redraw();
                return;
            }
        };
        let (w, h) = (state.config.width, state.config.height);
        if let Some(drawing) = &mut state.drawing {
            drawing.take_proxies();
        }
        let view = frame.texture.create_view(&Default::default());
        let mut encoder = state.gpu.device.create_command_encoder(&Default::default());
        match (&self.loaded, &state.drawing) {
            (Some(loaded), Some(drawing)) => {
                let camera = loaded.camera(w, h);
                let mut r = self.options.render;
                if !loaded.sectioned() {
                    r.section = None;
                }
                match drawing {
                    Drawing::Solid(pipeline, _) => pipeline.draw(
                        &state.gpu,
                        &mut encoder,
                        &view,
                        (&camera, &r),
                        &mut state.targets,
                    ),
                    Drawing::Scene(scene) => {
                        let fits = state
                            .depth
                            .as_ref()
                            .is_some_and(|d| (d.width(), d.height()) == (w, h));
                        if !fits {
                            state.depth = Some(scene.depth_target((w, h)));
                        }
                        let depth = state.depth.as_ref().expect("made above");
                        let depth = depth.create_view(&Default::default());
                        let colors: Vec<_> = loaded.file.solids.iter().map(|(_, c)| *c).collect();
                        scene.record(
                            &mut encoder,
                            (&view, &depth),
                            &camera,
                            |k| super::scene::solid_options(k, colors[k], &r),
                            super::proxy::miss_color(&camera, &r),
                        );
                    }
                }
            }
            // Nothing compiled yet: the background alone.
            _ => {
                let [r, g, b] = self.options.render.style.background;
                encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    color_attachments: &[Some(super::gpu::stored(
                        &view,
                        wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    ))],
                    ..Default::default()
                });
            }
        }
        state.gpu.queue.submit([encoder.finish()]);
        state.window.pre_present_notify();
        state.gpu.queue.present(frame);
        self.frames_drawn += 1;
        let limit = self
            .options
            .frames
            .or(self.options.screenshot.as_ref().map(|_| 1));
        let last = limit.is_some_and(|n| self.frames_drawn >= n);
        if let (Some(drawing), false) = (&mut state.drawing, last) {
            drawing.build_proxies(&state.gpu);
        }
        if last {
            if let Some(path) = self.options.screenshot.clone() {
                if let Err(e) = self.save(&path) {
                    return self.fail(event_loop, e);
                }
            }
            event_loop.exit();
        } else if limit.is_some() {
            state.window.request_redraw();
        }
    }

    /// Renders the current view offscreen and writes it as a PNG.
    fn save(&self, path: &Path) -> Result<(), String> {
        let (Some(state), Some(loaded)) = (&self.window, &self.loaded) else {
            return Err("nothing to save: the file has not compiled yet".to_string());
        };
        let camera = loaded.camera(state.config.width, state.config.height);
        let (options, hidden) = (&self.options.render, &Progress::hidden());
        let image = match loaded.file.scene {
            true => SceneRenderer::on_gpu(&state.gpu, &loaded.file.solids)
                .and_then(|scene| scene.render(&camera, options, hidden)),
            // A still, as `tpps render` draws one unless a pipeline is asked.
            false => {
                let pipeline = self.options.pipeline.unwrap_or(Pipeline::STILL);
                Renderer::on_gpu_with(&state.gpu, &loaded.file.solids[0].0, pipeline)
                    .and_then(|renderer| renderer.render(&camera, options, hidden))
            }
        }
        .map_err(|e| e.to_string())?;
        image.save_png(path).map_err(|e| e.to_string())?;
        crate::stderr_line!("saved {}", path.display());
        Ok(())
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: Key) {
        match key {
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Character(c) => match c.to_lowercase().as_str() {
                "q" => event_loop.exit(),
                "m" if self.options.render.section.is_some() => {
                    // As `tpps render` refuses --method paper with --section.
                    crate::stderr_line!("method: exact (the paper's method cannot cut: view without --section to compare)");
                }
                "m" => {
                    self.options.method = match self.options.method {
                        Method::Exact => Method::Paper,
                        Method::Paper => Method::Exact,
                    };
                    crate::stderr_line!("method: {:?}", self.options.method);
                    self.recompile();
                }
                "[" | "]" => {
                    // Move the section plane along its normal by 2% of the
                    // solid's size.
                    let radius = self.loaded.as_ref().map(|l| l.bounds().radius);
                    if let (Some(plane), Some(radius)) = (&mut self.options.render.section, radius)
                    {
                        let step = SECTION_STEP * radius;
                        plane.offset += if c.as_str() == "]" { step } else { -step };
                        crate::stderr_line!("section offset: {:.4}", plane.offset);
                        if let Some(state) = &self.window {
                            state.window.request_redraw();
                        }
                    }
                }
                "s" => {
                    self.options.render.shade = self.options.render.shade.next_interactive();
                    crate::stderr_line!("shading: {:?}", self.options.render.shade);
                }
                "p" => {
                    self.screenshots += 1;
                    let stem = self
                        .options
                        .path
                        .file_stem()
                        .unwrap_or_default()
                        .to_string_lossy();
                    let path = PathBuf::from(format!("tpps-{stem}-{}.png", self.screenshots));
                    if let Err(e) = self.save(&path) {
                        crate::stderr_line!("error: {e}");
                    }
                }
                "r" => self.reframe(&self.options.view.clone()),
                "f" => {
                    if let Some(view) = self.unframed() {
                        self.reframe(&view);
                    }
                }
                _ => return,
            },
            _ => return,
        }
        if let Some(state) = &self.window {
            state.window.request_redraw();
        }
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(state) => {
                crate::stderr_line!("{}", controls(self.options.render.section.is_some()));
                state.window.request_redraw();
                self.window = Some(state);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(state) = &mut self.window {
                    state.config.width = size.width.max(1);
                    state.config.height = size.height.max(1);
                    state.surface.configure(&state.gpu.device, &state.config);
                    state.window.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => self.draw(event_loop),
            WindowEvent::MouseInput {
                state: pressed,
                button: MouseButton::Left,
                ..
            } => {
                if pressed == ElementState::Released {
                    self.drag = None;
                } else {
                    self.drag = Some((f64::NAN, f64::NAN));
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = self.drag {
                    if x.is_finite() {
                        if let Some(loaded) = &mut self.loaded {
                            let view = &mut loaded.orbit.0;
                            view.theta_deg = view
                                .theta_deg
                                .map(|t| t - ORBIT_DEGREES_PER_PIXEL * (position.x - x));
                            let (lo, hi) = ORBIT_PHI_RANGE_DEG;
                            view.phi_deg = (view.phi_deg
                                - ORBIT_DEGREES_PER_PIXEL * (position.y - y))
                                .clamp(lo, hi);
                        }
                        if let Some(state) = &self.window {
                            state.window.request_redraw();
                        }
                    }
                    self.drag = Some((position.x, position.y));
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / WHEEL_PIXELS_PER_STEP,
                };
                if let Some(distance) = self
                    .loaded
                    .as_mut()
                    .and_then(|l| l.orbit.0.distance.as_mut())
                {
                    *distance *= ZOOM_PER_STEP.powf(steps);
                }
                if let Some(state) = &self.window {
                    state.window.request_redraw();
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.key(event_loop, event.logical_key)
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // Collapse a burst of file events (an editor's save) into one reload.
        if self.changes.try_recv().is_ok() {
            std::thread::sleep(Duration::from_millis(50));
            while self.changes.try_recv().is_ok() {}
            self.recompile();
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(
            Instant::now() + Duration::from_millis(100),
        ));
    }
}
