<?xml version="1.0" encoding="UTF-8"?>
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-actuate-project">
    <comment>Actuate project</comment>
    <sub-class-of type="application/json"/>
    <glob pattern="*.actuate.json" weight="60"/>
    <icon name="actuate"/>
  </mime-type>
</mime-info>
