//! `drillstab serve`: the local web explorer (`drillstab-web`) on 127.0.0.1 unless `--bind`
//! says otherwise. The rig file is read once here, at start; the server reads no file after.

use crate::args::ServeArgs;
use crate::config;
use anyhow::{Context, Result, bail};
use std::io::Write;
use std::process::ExitCode;

pub fn run(a: &ServeArgs) -> Result<ExitCode> {
    let rig = match &a.config {
        Some(path) => match config::rig(path)? {
            Some(rig) => rig,
            None => bail!(
                "{}: serve needs a rig description ([pipe], [collars], ...)",
                path.display()
            ),
        },
        None => drillstab_web::example_rig(),
    };
    if rig.operating.is_none() {
        bail!("the rig needs an [operating] point (rpm and weight_on_bit_n) for the explorer");
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the server's runtime")?;
    runtime.block_on(async {
        let addr = std::net::SocketAddr::new(a.bind, a.port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .with_context(|| format!("cannot listen on {addr}"))?;
        let local = listener.local_addr()?;
        let mut err = std::io::stderr().lock();
        if !a.bind.is_loopback() {
            writeln!(
                err,
                "warning: listening on {local}, reachable from the network: anyone who can reach it can run computations on this machine"
            )?;
        }
        writeln!(err, "drillstab serve: http://{local}/ (Ctrl-C to stop)")?;
        drop(err);
        let app = drillstab_web::App::new(rig);
        drillstab_web::serve(
            listener,
            drillstab_web::router(app),
            std::future::pending(),
        )
        .await
        .context("server failed")?;
        Ok(ExitCode::SUCCESS)
    })
}
