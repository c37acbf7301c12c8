<?xml version="1.0" encoding="UTF-8"?>
<!-- The scenario file type: JSON whose "format" is "polyform-scenario". The install-desktop option of polyform-gui puts it in $XDG_DATA_HOME/mime/packages/. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-polyform-scenario">
    <comment>Polyform scenario</comment>
    <sub-class-of type="application/json"/>
    <glob pattern="*.polyform.json"/>
    <magic priority="60">
      <match type="string" value="&quot;polyform-scenario&quot;" offset="0:256"/>
    </magic>
  </mime-type>
</mime-info>
