# Settings: a system settings app (network, display, sound, privacy, about).
name: settings
title: Settings
device_class: phone
icon: settings
state: {wifi: false, network: "", bt: false, dark: false, brightness: 60, ringer: 70, dnd: false, location: false, saved: false}
start: main
screens:
  - id: main
    title: Settings
    enter_lines: 6
    widgets:
      - {id: search, kind: icon, icon: search, box: [316, 54, 404, 100], action: {lines: 2, goto: search}}
      - {id: account, kind: image, icon: user, height: 160}
      - {id: account_name, kind: text, text: "Signed in as guest"}
      - {id: display_btn, kind: button, text: Display, action: {lines: 2, goto: display}}
      - {id: privacy_btn, kind: button, text: Privacy, action: {lines: 2, goto: privacy}}
      - id: sections
        kind: list
        rows:
          - {text: Network, subtitle: "Wi-Fi, Bluetooth", icon: settings}
          - {text: Display, subtitle: "Brightness, dark theme", icon: star}
          - {text: Sound, subtitle: "Ringer, do not disturb", icon: bell}
          - {text: Privacy, subtitle: Location, icon: lock}
          - {text: About phone, subtitle: "Model, version", icon: settings}
        row_action:
          handler: main.open
          lines: 3
          guard: "item < 2"
          then_lines: 1
          goto: network
          else: {lines: 1, goto: sound}
  - id: network
    title: Network
    back_button: true
    enter_lines: 6
    widgets:
      - id: wifi
        kind: switch
        text: Wi-Fi
        bind: wifi
        action: {lines: 3, guard: "wifi", then_lines: 2, else: {lines: 2, set: {network: "\"\""}}}
      - {id: bt, kind: switch, text: Bluetooth, bind: bt, action: {lines: 2, guard: "bt", then_lines: 1, else: {lines: 1}}}
      - {id: ssid, kind: input, text: Network name, bind: network, sample: "home"}
      - id: join
        kind: button
        text: Join network
        action: {lines: 5, guard: "wifi and network != \"\"", set: {saved: true}, then_lines: 3, else: {lines: 2}}
  - id: display
    title: Display
    back_button: true
    enter_lines: 5
    widgets:
      - {id: dark, kind: switch, text: Dark theme, bind: dark, action: {lines: 2}}
      - {id: bright, kind: slider, text: Brightness, bind: brightness, min: 0, max: 100,
         action: {lines: 3, guard: "brightness < 10", then_lines: 2, else: {lines: 1}}}
      - {id: preview, kind: image, icon: star, height: 220}
      - id: apply
        kind: button
        text: Apply
        action: {lines: 4, guard: "dark", then_lines: 2, else: {lines: 2}, goto: applied}
  - id: applied
    title: Display updated
    modal: true
    enter_lines: 2
    widgets:
      - {id: applied_text, kind: text, text: "Changes saved"}
      - {id: applied_ok, kind: button, text: OK, action: {lines: 1, back: true}}
  - id: sound
    title: Sound
    back_button: true
    enter_lines: 5
    widgets:
      - {id: ringer, kind: slider, text: Ringer volume, bind: ringer, min: 0, max: 100, action: {lines: 2}}
      - {id: dnd, kind: switch, text: Do not disturb, bind: dnd, action: {lines: 3, guard: "dnd", then_lines: 2, else: {lines: 1}}}
      - {id: tones, kind: button, text: Ringtones, action: {lines: 2, goto: tones}}
  - id: tones
    title: Ringtones
    back_button: true
    enter_lines: 4
    widgets:
      - id: tone_list
        kind: list
        rows: [Chime, Marimba, Bells, Harp, Digital, Classic, Echo, Breeze, Ripple, Pulse]
        row_action: {handler: tones.pick, lines: 3, guard: "ringer > 0", then_lines: 2, else: {lines: 2}}
  - id: privacy
    title: Privacy
    back_button: true
    enter_lines: 5
    widgets:
      - {id: location, kind: switch, text: Location, bind: location, action: {lines: 3}}
      - {id: perms, kind: text, text: "3 apps use location"}
      - {id: about_btn, kind: button, text: About phone, action: {lines: 2, goto: about}}
  - id: about
    title: About phone
    back_button: true
    enter_lines: 4
    widgets:
      - {id: model, kind: text, text: "Model SIM-1"}
      - {id: version, kind: text, text: "Version 14"}
      - {id: phone_img, kind: image, icon: settings, height: 200}
      - {id: update, kind: button, text: Check for update, action: {lines: 4, guard: "saved", then_lines: 3, else: {lines: 2}}}
  - id: search
    title: Search
    back_button: true
    enter_lines: 3
    widgets:
      - id: results
        kind: list
        rows: [Wi-Fi, Bluetooth, Brightness, Dark theme, Ringer, Location]
        row_action: {handler: search.pick, lines: 2, guard: "item < 2", goto: network, then_lines: 1, else: {lines: 1, goto: display}}
crashes:
  - {id: crash_bt_join, screen: network, widget: join, when: "bt and wifi and network != \"\""}
  - {id: crash_dnd_silent, screen: sound, widget: dnd, when: "value and ringer == 0"}
