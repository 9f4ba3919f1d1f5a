// vendor.js and the parts of three-vrm and its animation loader that the
// dance page uses for a VRM avatar dancing a VRM animation (.vrma), bundled
// by scripts/web_vendor.sh into vendor-vrm.min.js (the same global,
// `dance2gltfVendor`).
export * from './vendor.js';
export { VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';
export { VRMAnimationLoaderPlugin, createVRMAnimationClip } from '@pixiv/three-vrm-animation';
