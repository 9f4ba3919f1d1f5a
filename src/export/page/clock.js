// ---- The song's clock -----------------------------------------------

/**
 * The time everything follows: the song's playback position, seconds
 * into the song file. Without a song, the wall clock.
 */
function songClock(file, start, end) {
  if (!file) {
    let at = start;
    let since = null;
    const now = () => performance.now() / 1000;
    return {
      audio: null,
      time: () => (since === null ? at : Math.min(end, at + now() - since)),
      playing: () => since !== null,
      play() {
        if (this.time() >= end) at = start;
        since = now();
        return Promise.resolve();
      },
      pause() {
        at = this.time();
        since = null;
      },
      seek(t) {
        at = t;
        if (since !== null) since = now();
        return Promise.resolve();
      },
    };
  }
  const audio = new Audio();
  audio.preload = 'auto';
  // A loop's music plays round and round with it.
  audio.loop = Boolean(info.looped);
  audio.src = URL.createObjectURL(new Blob([file.bytes], { type: file.type }));
  const seeked = () =>
    new Promise((resolve) => {
      if (!audio.seeking) return resolve();
      audio.addEventListener('seeked', () => resolve(), { once: true });
    });
  return {
    audio,
    time: () => audio.currentTime,
    playing: () => !audio.paused && !audio.ended,
    async play() {
      if (audio.currentTime >= end - 1e-3 || audio.currentTime < start) {
        audio.currentTime = start;
        await seeked();
      }
      await audio.play();
    },
    pause() {
      audio.pause();
    },
    async seek(t) {
      audio.currentTime = t;
      await seeked();
    },
    loaded: () =>
      new Promise((resolve, reject) => {
        if (audio.readyState >= 1) return resolve();
        audio.addEventListener('loadedmetadata', () => resolve(), { once: true });
        audio.addEventListener('error', () => reject(new Error('the song cannot be played')), {
          once: true,
        });
      }),
  };
}
